// NodeHandle_, Publisher and Subscriber<MsgT> with the ros_lib API subset: initNode, advertise,
// subscribe, spinOnce, connected, now, getParam (int/float), logdebug..logfatal, getHardware.
// Protocol (FIRMWARE.md "rosserial serial protocol"): frames
//   0xFF 0xFE len_lo len_hi len_chk topic_lo topic_hi payload msg_chk
// with len_chk = 255 - (len_lo + len_hi) % 256 and msg_chk = 255 - (topic + payload) % 256.
#ifndef ROS_LIB_MINI_NODE_HANDLE_H
#define ROS_LIB_MINI_NODE_HANDLE_H

#include <stdint.h>
#include <string.h>

#include "ros/msg.h"
#include "ros/time.h"
#include "rosserial_msgs/Log.h"
#include "rosserial_msgs/TopicInfo.h"
#include "std_msgs/Time.h"

namespace ros {

const uint8_t PROTOCOL_VER = 0xFE;       // rev 1 (hydro .. noetic)
const uint32_t SYNC_SECONDS = 5;         // time request every SYNC_SECONDS * 500 ms
const uint32_t MODE_TIMEOUT_MS = 20;     // a frame must complete within this after its 0xFF
const uint32_t SYNC_LOST_FACTOR_MS = 2200;  // unconfigured after SYNC_SECONDS * this without reply
const int MAX_PARAM_VALUES = 4;          // values kept from one parameter response

class NodeHandleBase_ {
 public:
  virtual int publish(int id, const Msg* msg) = 0;
  virtual bool connected() = 0;
};

class Publisher {
 public:
  Publisher(const char* topic_name, Msg* msg, int endpoint = rosserial_msgs::TopicInfo::ID_PUBLISHER)
      : topic_(topic_name), msg_(msg), id_(0), endpoint_(endpoint), nh_(0) {}
  int publish(const Msg* msg) { return nh_ ? nh_->publish(id_, msg) : 0; }
  int getEndpointType() { return endpoint_; }
  const char* topic_;
  Msg* msg_;
  int id_;
  int endpoint_;
  NodeHandleBase_* nh_;
};

class Subscriber_ {
 public:
  virtual void callback(unsigned char* data) = 0;
  virtual int getEndpointType() = 0;
  virtual const char* getMsgType() = 0;
  virtual const char* getMsgMD5() = 0;
  const char* topic_;
  int id_;
};

template <typename MsgT>
class Subscriber : public Subscriber_ {
 public:
  typedef void (*CallbackT)(const MsgT&);
  Subscriber(const char* topic_name, CallbackT cb, int endpoint = rosserial_msgs::TopicInfo::ID_SUBSCRIBER)
      : cb_(cb), endpoint_(endpoint) {
    topic_ = topic_name;
    id_ = 0;
  }
  void callback(unsigned char* data) override {
    msg.deserialize(data);
    cb_(msg);
  }
  int getEndpointType() override { return endpoint_; }
  const char* getMsgType() override { return msg.getType(); }
  const char* getMsgMD5() override { return msg.getMD5(); }
  MsgT msg;

 private:
  CallbackT cb_;
  int endpoint_;
};

template <class Hardware, int MAX_SUBSCRIBERS, int MAX_PUBLISHERS, int INPUT_SIZE, int OUTPUT_SIZE>
class NodeHandle_ : public NodeHandleBase_ {
 public:
  NodeHandle_() { memset(this->zero_begin(), 0, this->zero_size()); }

  Hardware* getHardware() { return &hardware_; }

  void initNode() {
    hardware_.init();
    mode_ = MODE_FIRST_FF;
    configured_ = false;
    topic_ = 0;
  }

  bool advertise(Publisher& p) {
    for (int i = 0; i < MAX_PUBLISHERS; ++i) {
      if (publishers_[i] == 0) {
        publishers_[i] = &p;
        p.id_ = 100 + MAX_SUBSCRIBERS + i;
        p.nh_ = this;
        return true;
      }
    }
    return false;
  }

  template <typename SubT>
  bool subscribe(SubT& s) {
    for (int i = 0; i < MAX_SUBSCRIBERS; ++i) {
      if (subscribers_[i] == 0) {
        subscribers_[i] = &s;
        s.id_ = 100 + i;
        return true;
      }
    }
    return false;
  }

  bool connected() override { return configured_; }

  // Reads every waiting byte through the frame parser, dispatches complete frames and keeps
  // the time synchronisation alive. Returns 0, or -1 / -2 as ros_lib (sync lost / no progress).
  int spinOnce() {
    uint32_t c_time = hardware_.time();
    if (configured_ && (c_time - last_sync_receive_time_) > (SYNC_SECONDS * SYNC_LOST_FACTOR_MS)) {
      configured_ = false;
    }
    if (mode_ != MODE_FIRST_FF && (int32_t)(c_time - last_msg_timeout_time_) > 0) {
      mode_ = MODE_FIRST_FF;
    }
    for (;;) {
      int data = hardware_.read();
      if (data < 0) break;
      if (parseByte((uint8_t)data, c_time)) break;  // a topic request: return at once as ros_lib
    }
    if (configured_ && (c_time - last_sync_time_) > (SYNC_SECONDS * 500UL)) {
      requestSyncTime();
      last_sync_time_ = c_time;
    }
    return 0;
  }

  Time now() {
    uint32_t ms = hardware_.time();
    Time t(sec_offset_, nsec_offset_);
    return t.addMillis(ms);
  }

  // Parameter requests (topic 6): the host answers with int32[] ints, float32[] floats,
  // string[] strings, or nothing (missing parameter). Waits up to timeout_ms running spinOnce.
  bool getParam(const char* name, int* param, int length = 1, int timeout = 1000) {
    if (!requestParam(name, timeout) || param_n_ints_ != length) return false;
    for (int i = 0; i < length; ++i) param[i] = (int)param_ints_[i];
    return true;
  }
  bool getParam(const char* name, float* param, int length = 1, int timeout = 1000) {
    if (!requestParam(name, timeout) || param_n_floats_ != length) return false;
    for (int i = 0; i < length; ++i) param[i] = param_floats_[i];
    return true;
  }

  void logdebug(const char* msg) { log(rosserial_msgs::Log::ROSDEBUG, msg); }
  void loginfo(const char* msg) { log(rosserial_msgs::Log::INFO, msg); }
  void logwarn(const char* msg) { log(rosserial_msgs::Log::WARN, msg); }
  void logerror(const char* msg) { log(rosserial_msgs::Log::ERROR, msg); }
  void logfatal(const char* msg) { log(rosserial_msgs::Log::FATAL, msg); }

  int publish(int id, const Msg* msg) override {
    if (id >= 100 && !configured_) return 0;
    int l = msg->serialize(message_out_ + 7);
    return writeFrame(id, l);
  }

 private:
  enum {
    MODE_FIRST_FF = 0,
    MODE_PROTOCOL_VER,
    MODE_SIZE_L,
    MODE_SIZE_H,
    MODE_SIZE_CHECKSUM,
    MODE_TOPIC_L,
    MODE_TOPIC_H,
    MODE_MESSAGE,
    MODE_MSG_CHECKSUM
  };

  void* zero_begin() { return &publishers_[0]; }
  size_t zero_size() { return (size_t)((uint8_t*)&zero_end_ - (uint8_t*)&publishers_[0]); }

  // One byte through the state machine; true when a topic request was handled.
  bool parseByte(uint8_t data, uint32_t c_time) {
    checksum_ += data;
    switch (mode_) {
      case MODE_FIRST_FF:
        if (data == 0xFF) {
          mode_ = MODE_PROTOCOL_VER;
          last_msg_timeout_time_ = c_time + MODE_TIMEOUT_MS;
        } else if (hardware_.time() - c_time > SYNC_SECONDS * 1000UL) {
          configured_ = false;  // reading garbage for too long: start over
          return true;
        }
        break;
      case MODE_PROTOCOL_VER:
        if (data == PROTOCOL_VER) {
          mode_ = MODE_SIZE_L;
        } else {
          mode_ = MODE_FIRST_FF;
          if (!configured_) requestSyncTime();  // let the host see our protocol version
        }
        break;
      case MODE_SIZE_L:
        bytes_ = data;
        index_ = 0;
        checksum_ = data;
        mode_ = MODE_SIZE_H;
        break;
      case MODE_SIZE_H:
        bytes_ += (uint16_t)data << 8;
        mode_ = MODE_SIZE_CHECKSUM;
        break;
      case MODE_SIZE_CHECKSUM:
        mode_ = ((checksum_ % 256) == 255 && bytes_ <= INPUT_SIZE) ? MODE_TOPIC_L : MODE_FIRST_FF;
        break;
      case MODE_TOPIC_L:
        topic_ = data;
        checksum_ = data;
        mode_ = MODE_TOPIC_H;
        break;
      case MODE_TOPIC_H:
        topic_ += (uint16_t)data << 8;
        mode_ = bytes_ == 0 ? MODE_MSG_CHECKSUM : MODE_MESSAGE;
        break;
      case MODE_MESSAGE:
        message_in_[index_++] = data;
        if (--bytes_ == 0) mode_ = MODE_MSG_CHECKSUM;
        break;
      case MODE_MSG_CHECKSUM:
        mode_ = MODE_FIRST_FF;
        if ((checksum_ % 256) == 255) return dispatch(c_time);
        break;
    }
    return false;
  }

  bool dispatch(uint32_t c_time) {
    if (topic_ == rosserial_msgs::TopicInfo::ID_PUBLISHER) {
      requestSyncTime();
      negotiateTopics();
      last_sync_time_ = c_time;
      last_sync_receive_time_ = c_time;
      return true;
    }
    if (topic_ == rosserial_msgs::TopicInfo::ID_TIME) {
      syncTime(message_in_);
    } else if (topic_ == rosserial_msgs::TopicInfo::ID_PARAMETER_REQUEST) {
      readParamResponse(message_in_, index_);
    } else if (topic_ == rosserial_msgs::TopicInfo::ID_TX_STOP) {
      configured_ = false;
    } else if (topic_ >= 100 && topic_ < 100 + MAX_SUBSCRIBERS && subscribers_[topic_ - 100] != 0) {
      subscribers_[topic_ - 100]->callback(message_in_);
    }
    return false;
  }

  void negotiateTopics() {
    rosserial_msgs::TopicInfo ti;
    for (int i = 0; i < MAX_PUBLISHERS; ++i) {
      Publisher* p = publishers_[i];
      if (p == 0) continue;
      ti.topic_id = p->id_;
      ti.topic_name = p->topic_;
      ti.message_type = p->msg_->getType();
      ti.md5sum = p->msg_->getMD5();
      ti.buffer_size = OUTPUT_SIZE;
      publish(p->getEndpointType(), &ti);
    }
    for (int i = 0; i < MAX_SUBSCRIBERS; ++i) {
      Subscriber_* s = subscribers_[i];
      if (s == 0) continue;
      ti.topic_id = s->id_;
      ti.topic_name = s->topic_;
      ti.message_type = s->getMsgType();
      ti.md5sum = s->getMsgMD5();
      ti.buffer_size = INPUT_SIZE;
      publish(s->getEndpointType(), &ti);
    }
    configured_ = true;
  }

  void requestSyncTime() {
    std_msgs::Time t;
    publish(rosserial_msgs::TopicInfo::ID_TIME, &t);
    rt_time_ = hardware_.time();
  }

  // Host time plus the whole request->reply delay, stored as an offset against millis().
  void syncTime(unsigned char* data) {
    std_msgs::Time t;
    uint32_t offset = hardware_.time() - rt_time_;
    t.deserialize(data);
    t.data.addMillis(offset);
    setNow(t.data);
    last_sync_receive_time_ = hardware_.time();
  }

  void setNow(const Time& host_now) {
    uint32_t ms = hardware_.time();
    // offset = host_now - ms, kept as (sec, nsec) with nsec in [0, 1e9)
    int64_t total_ns = (int64_t)host_now.sec * 1000000000LL + host_now.nsec - (int64_t)ms * 1000000LL;
    sec_offset_ = (uint32_t)(total_ns / 1000000000LL);
    nsec_offset_ = (uint32_t)(total_ns % 1000000000LL);
  }

  bool requestParam(const char* name, int timeout_ms) {
    param_received_ = false;
    unsigned char* out = message_out_ + 7;
    int l = Msg::put_string(out, name);
    writeFrame(rosserial_msgs::TopicInfo::ID_PARAMETER_REQUEST, l);
    uint32_t end_time = hardware_.time() + (uint32_t)timeout_ms;
    while (!param_received_) {
      spinOnce();
      if ((int32_t)(hardware_.time() - end_time) > 0) {
        logwarn("Failed to get param: timeout expired");
        return false;
      }
    }
    return true;
  }

  // RequestParamResponse: int32[] ints, float32[] floats, string[] strings (strings skipped).
  void readParamResponse(const unsigned char* data, uint16_t length) {
    uint16_t o = 0;
    if (length < 8) return;
    uint32_t n = Msg::get_u32(data);
    o = 4;
    if (o + 4 * n + 4 > length) return;
    param_n_ints_ = (int)n;
    for (uint32_t i = 0; i < n; ++i, o += 4) {
      if (i < (uint32_t)MAX_PARAM_VALUES) param_ints_[i] = (int32_t)Msg::get_u32(data + o);
    }
    n = Msg::get_u32(data + o);
    o += 4;
    if (o + 4 * n > length) return;
    param_n_floats_ = (int)n;
    for (uint32_t i = 0; i < n; ++i, o += 4) {
      if (i < (uint32_t)MAX_PARAM_VALUES) param_floats_[i] = Msg::get_float(data + o);
    }
    if (param_n_ints_ > MAX_PARAM_VALUES) param_n_ints_ = -1;      // too long: never matches
    if (param_n_floats_ > MAX_PARAM_VALUES) param_n_floats_ = -1;
    param_received_ = true;
  }

  void log(uint8_t level, const char* msg) {
    rosserial_msgs::Log l;
    l.level = level;
    l.msg = msg;
    publish(rosserial_msgs::TopicInfo::ID_LOG, &l);
  }

  // Header and checksums around a payload already serialised at message_out_ + 7.
  int writeFrame(int id, int l) {
    if (l + 8 > OUTPUT_SIZE) return -1;
    message_out_[0] = 0xFF;
    message_out_[1] = PROTOCOL_VER;
    message_out_[2] = (uint8_t)(l & 0xFF);
    message_out_[3] = (uint8_t)(l >> 8);
    message_out_[4] = 255 - ((message_out_[2] + message_out_[3]) % 256);
    message_out_[5] = (uint8_t)(id & 0xFF);
    message_out_[6] = (uint8_t)(id >> 8);
    int chk = 0;
    for (int i = 5; i < l + 7; ++i) chk += message_out_[i];
    message_out_[l + 7] = 255 - (chk % 256);
    hardware_.write(message_out_, l + 8);
    return l + 8;
  }

  Hardware hardware_;
  // Everything from here to zero_end_ is zeroed by the constructor.
  Publisher* publishers_[MAX_PUBLISHERS];
  Subscriber_* subscribers_[MAX_SUBSCRIBERS];
  unsigned char message_in_[INPUT_SIZE];
  unsigned char message_out_[OUTPUT_SIZE];
  uint8_t mode_;
  uint16_t bytes_;
  uint16_t topic_;
  uint16_t index_;
  uint16_t checksum_;
  bool configured_;
  bool param_received_;
  uint32_t rt_time_;
  uint32_t sec_offset_;
  uint32_t nsec_offset_;
  uint32_t last_sync_time_;
  uint32_t last_sync_receive_time_;
  uint32_t last_msg_timeout_time_;
  int param_n_ints_;
  int param_n_floats_;
  int32_t param_ints_[MAX_PARAM_VALUES];
  float param_floats_[MAX_PARAM_VALUES];
  uint8_t zero_end_;
};

}  // namespace ros

#endif
