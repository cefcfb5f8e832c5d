"""serial_node: rosserial host bridge (drop-in for rosserial_python serial_node.py, same ~port/~baud).

Speaks the rosserial "rev 1" protocol (rosserial_protocol.py) with the platform firmware: topic
negotiation with md5 checks, time replies, parameters, log relay, TX_STOP on shutdown,
resynchronisation after sync loss or a device reset; corrupt frames are dropped and counted.
`--bridge auto|ours|rosserial_python` (launch arg): auto and rosserial_python exec the real
rosserial_python serial_node.py when it is installed, with the same ROS arguments.
/diagnostics through diagnostic_updater: ``<node>: rosserial link`` (hardware_id = the port) every
``diagnostics_period_s`` of wall time: the sync state (ERROR while not synced), frame counters and
the rate of frames from the device.
"""
import io
import os
import sys
import termios
import threading
import time

import diagnostic_updater
import roslib.message
import roslib.packages
import rospy
import serial
from diagnostic_msgs.msg import DiagnosticStatus

from agv_common.diagnostics import RateMeter

from rotating_platform_arduino import rosserial_protocol as rp
from rotating_platform_arduino.params import BRIDGE_MODES, BridgeParams, ParamError, split_bridge_arg

_LOG_BY_LEVEL = {rp.LOG_DEBUG: rospy.logdebug, rp.LOG_INFO: rospy.loginfo, rp.LOG_WARN: rospy.logwarn,
                 rp.LOG_ERROR: rospy.logerr, rp.LOG_FATAL: rospy.logfatal}


class SerialBridge:
    """One serial link to one rosserial device."""

    def __init__(self, params: BridgeParams):
        self.p = params
        self.parser = rp.FrameParser(frame_timeout_s=params.serial_timeout_s)
        self.lock = threading.RLock()
        self.ser = None
        self.publishers = {}      # topic id -> (rospy.Publisher, message class)
        self.subscribers = {}     # topic name -> [rospy.Subscriber, type, topic id]
        self.device_in_size = None
        self.last_sync = time.monotonic()
        self.synced_once = False
        self.last_request = 0.0
        self.counts = {"unknown_id": 0, "bad_payload": 0, "md5_mismatch": 0, "oversize_dropped": 0,
                       "write_errors": 0, "sync_lost": 0, "time_requests": 0}
        self.updater = diagnostic_updater.Updater()
        self.updater.setHardwareID(self.p.port)
        self.updater.add("rosserial link", self.diagnose)
        self.frame_rate = RateMeter(5.0)   # frames from the device per second (wall time)
        self.forced = None                 # (level, message) of a forced status (sync lost)
        self.next_diag = 0.0

    # -- link ---------------------------------------------------------------------------------
    def open(self) -> bool:
        """Opens the port, waits for the device's reset, flushes and requests its topics."""
        try:
            ser = serial.Serial(self.p.port, self.p.baud, timeout=self.p.read_timeout_s,
                                write_timeout=self.p.write_timeout_s)
        except (serial.SerialException, OSError) as e:
            rospy.logerr_throttle(self.p.log_throttle_s, "Error opening serial: %s" % e)
            return False
        rospy.loginfo("Connecting to %s at %d baud" % (self.p.port, self.p.baud))
        time.sleep(self.p.open_wait_s)  # wall time: /clock may not run yet
        try:
            ser.reset_input_buffer()
        except (serial.SerialException, OSError, termios.error) as e:
            rospy.logerr_throttle(self.p.log_throttle_s, "Error flushing serial: %s" % e)
            ser.close()
            return False
        with self.lock:
            self.ser = ser
        self.parser = rp.FrameParser(frame_timeout_s=self.p.serial_timeout_s, counters=self.parser.counters)
        self.request_topics()
        self.last_sync = time.monotonic()
        return True

    def close(self) -> None:
        with self.lock:
            if self.ser is not None:
                try:
                    self.ser.close()
                except (serial.SerialException, OSError):
                    pass
            self.ser = None

    def write(self, data: bytes) -> None:
        with self.lock:
            if self.ser is None:
                return
            try:
                self.ser.write(data)
            except (serial.SerialException, serial.SerialTimeoutException, OSError) as e:
                self.counts["write_errors"] += 1
                rospy.logerr_throttle(self.p.log_throttle_s, "Write to %s failed: %s" % (self.p.port, e))

    def request_topics(self) -> None:
        self.last_request = time.monotonic()
        self.write(rp.TOPIC_REQUEST)

    def shutdown(self) -> None:
        """TX_STOP, so the device stops publishing until the next topic request."""
        rospy.loginfo("Sending tx stop request")
        self.write(rp.TX_STOP)
        self.close()

    # -- main loop ----------------------------------------------------------------------------
    def spin(self) -> None:
        while not rospy.is_shutdown():
            if self.ser is None and not self.open():
                time.sleep(self.p.reopen_period_s)
                continue
            try:
                data = self.ser.read(max(1, self.ser.in_waiting))
            except (serial.SerialException, OSError, TypeError, AttributeError) as e:
                rospy.logerr("Serial link %s lost (%s); reopening" % (self.p.port, e))
                self.close()
                continue
            for topic_id, payload in self.parser.feed(data, time.monotonic()):
                self.frame_rate.tick(time.monotonic())
                self.dispatch(topic_id, payload)
            self.report_rejects()
            self.watchdog()
            self.publish_diagnostics()

    def report_rejects(self) -> None:
        reason = self.parser.pop_reject()
        if reason == "bad_length_checksum":
            rospy.logwarn_throttle(self.p.log_throttle_s, "wrong checksum for msg length, dropping message.")
        elif reason == "bad_version":
            rospy.logwarn_throttle(self.p.log_throttle_s, "Mismatched protocol version in packet: lost sync "
                                   "or rosserial_python is from different ros release than the rosserial client")
        elif reason == "timeouts":
            # as rosserial: a frame that does not complete within the serial timeout -> flush, re-request
            rospy.logwarn_throttle(self.p.log_throttle_s, "Frame incomplete after %.1f s: flushing the port and "
                                   "requesting topics" % self.p.serial_timeout_s)
            with self.lock:
                try:
                    if self.ser is not None:
                        self.ser.reset_input_buffer()
                        self.ser.reset_output_buffer()
                except (serial.SerialException, OSError, termios.error):
                    pass
            self.request_topics()
        elif reason:
            rospy.logdebug_throttle(self.p.log_throttle_s, "dropped frame: %s" % reason)

    def watchdog(self) -> None:
        now = time.monotonic()
        if now - self.last_sync <= self.p.sync_timeout_s:
            return
        self.counts["sync_lost"] += 1
        if self.synced_once:
            rospy.logerr("Lost sync with device, restarting...")
        else:
            rospy.logerr("Unable to sync with device; possible link problem or link software version mismatch "
                         "such as hydro rosserial_python with groovy Arduino")
        self.publish_diagnostics(force=True, level=DiagnosticStatus.ERROR, message="no sync with device")
        self.last_sync = now
        self.parser = rp.FrameParser(frame_timeout_s=self.p.serial_timeout_s, counters=self.parser.counters)
        self.request_topics()

    # -- frames -------------------------------------------------------------------------------
    def dispatch(self, topic_id: int, payload: bytes) -> None:
        try:
            if topic_id in (rp.ID_PUBLISHER, rp.ID_SUBSCRIBER):
                info = rp.TopicInfo.decode(payload)
                (self.setup_publisher if topic_id == rp.ID_PUBLISHER else self.setup_subscriber)(info)
            elif topic_id == rp.ID_TIME:
                self.handle_time()
            elif topic_id == rp.ID_PARAMETER_REQUEST:
                self.handle_param(rp.decode_param_request(payload))
            elif topic_id == rp.ID_LOG:
                level, text = rp.decode_log(payload)
                _LOG_BY_LEVEL.get(level, rospy.loginfo)(text)
            elif topic_id >= rp.FIRST_USER_ID:
                self.handle_data(topic_id, payload)
            else:
                rospy.logwarn_throttle(self.p.log_throttle_s, "Unsupported rosserial topic id %d ignored" % topic_id)
        except (rp.ProtocolError, ValueError) as e:
            self.counts["bad_payload"] += 1
            rospy.logwarn_throttle(self.p.log_throttle_s, "Malformed frame on topic id %d dropped: %s" % (topic_id, e))

    def _message_class(self, info: rp.TopicInfo):
        cls = roslib.message.get_message_class(info.message_type)
        if cls is None:
            rospy.logerr("Unknown message type %s for %s" % (info.message_type, info.topic_name))
            return None
        if cls._md5sum != info.md5sum:
            self.counts["md5_mismatch"] += 1
            rospy.logerr("Mismatched md5sum for %s (%s): device %s, host %s" % (
                info.topic_name, info.message_type, info.md5sum, cls._md5sum))
            return None
        return cls

    def setup_publisher(self, info: rp.TopicInfo) -> None:
        cls = self._message_class(info)
        if cls is None:
            return
        old = self.publishers.get(info.topic_id)
        if old is not None and old[0].resolved_name == rospy.resolve_name(info.topic_name) and old[1] is cls:
            return
        pub = rospy.Publisher(info.topic_name, cls, queue_size=self.p.publisher_queue_size)
        self.publishers[info.topic_id] = (pub, cls)
        rospy.loginfo("Setup publisher on %s [%s]" % (info.topic_name, info.message_type))

    def setup_subscriber(self, info: rp.TopicInfo) -> None:
        cls = self._message_class(info)
        if cls is None:
            return
        if self.device_in_size is None:
            self.device_in_size = info.buffer_size
        old = self.subscribers.get(info.topic_name)
        if old is not None and old[1] == info.message_type:
            old[2] = info.topic_id
            return
        if old is not None:
            old[0].unregister()
        entry = [None, info.message_type, info.topic_id]
        entry[0] = rospy.Subscriber(info.topic_name, cls, self._forward, callback_args=entry)
        self.subscribers[info.topic_name] = entry
        rospy.loginfo("Setup subscriber on %s [%s]" % (info.topic_name, info.message_type))

    def _forward(self, msg, entry) -> None:
        buf = io.BytesIO()
        msg.serialize(buf)
        payload = buf.getvalue()
        if self.device_in_size is not None and len(payload) > self.device_in_size:
            self.counts["oversize_dropped"] += 1
            rospy.logwarn_throttle(self.p.log_throttle_s, "Message of %d bytes larger than the device's %d-byte "
                                   "buffer: dropped" % (len(payload), self.device_in_size))
            return
        self.write(rp.frame(entry[2], payload))

    def handle_time(self) -> None:
        t = rospy.Time.now()
        self.write(rp.frame(rp.ID_TIME, rp.encode_time(t.secs, t.nsecs)))
        self.counts["time_requests"] += 1
        self.last_sync = time.monotonic()
        self.synced_once = True

    def handle_param(self, name: str) -> None:
        try:
            value = rospy.get_param(name)
        except KeyError:
            rospy.logerr("Parameter %s does not exist" % name)
            return
        try:
            payload = rp.encode_param_response(value)
        except ValueError as e:
            rospy.logerr("Cannot send param %s: %s" % (name, e))
            return
        self.write(rp.frame(rp.ID_PARAMETER_REQUEST, payload))

    def handle_data(self, topic_id: int, payload: bytes) -> None:
        entry = self.publishers.get(topic_id)
        if entry is None:
            self.counts["unknown_id"] += 1
            rospy.logwarn_throttle(self.p.log_throttle_s, "Tried to publish before configured, topic id %d" % topic_id)
            if time.monotonic() - self.last_request > 1.0:
                self.request_topics()
            return
        msg = entry[1]()
        try:
            msg.deserialize(payload)
        except Exception as e:  # genpy raises DeserializationError or struct.error
            self.counts["bad_payload"] += 1
            rospy.logwarn_throttle(self.p.log_throttle_s, "Cannot deserialize topic id %d: %s" % (topic_id, e))
            return
        entry[0].publish(msg)

    # -- diagnostics --------------------------------------------------------------------------
    def publish_diagnostics(self, force: bool = False, level: int = None, message: str = "") -> None:
        now = time.monotonic()
        if not force and now < self.next_diag:
            return
        self.next_diag = now + self.p.diagnostics_period_s
        self.forced = (level, message) if level is not None else None
        self.updater.force_update()

    def diagnose(self, st):
        """diagnostic_updater task: the sync state and the link's counters."""
        now = time.monotonic()
        synced = self.synced_once and now - self.last_sync <= self.p.sync_timeout_s
        level = DiagnosticStatus.OK if synced else DiagnosticStatus.ERROR
        message = "synced" if synced else "not synced"
        if self.forced is not None:
            level, message = self.forced[0], self.forced[1] or message
        st.summary(level, message)
        c = self.parser.counters
        values = dict(self.counts, frames=c.frames, rejected_frames=c.rejected(), bad_version=c.bad_version,
                      bad_length_checksum=c.bad_length_checksum, bad_message_checksum=c.bad_message_checksum,
                      too_long=c.too_long, frame_timeouts=c.timeouts, skipped_bytes=c.skipped_bytes)
        values["sync"] = "synced" if synced else ("lost" if self.synced_once else "never")
        values["in/frames/rate_hz"] = "%.6g" % self.frame_rate.rate_hz(now)
        values["s_since_sync"] = "%.3f" % (now - self.last_sync)
        for k, v in sorted(values.items()):
            st.add(k, str(v))
        return st


def _exec_rosserial_python(mode: str, argv) -> None:
    """auto / rosserial_python: replace this process by rosserial_python's serial_node.py if installed."""
    if mode not in ("auto", "rosserial_python"):
        return
    try:
        found = roslib.packages.find_node("rosserial_python", "serial_node.py")
    except Exception:  # rospkg.ResourceNotFound and friends
        found = []
    if found:
        os.execv(found[0], [found[0]] + list(argv[1:]))
    if mode == "rosserial_python":
        sys.stderr.write("serial_node: --bridge rosserial_python requested but rosserial_python is not "
                         "installed; running the rotating_platform_arduino bridge instead\n")


def main() -> None:
    mode, argv = split_bridge_arg(sys.argv)
    if mode not in BRIDGE_MODES:
        sys.stderr.write("serial_node: unknown --bridge %s (auto|ours|rosserial_python); using ours\n" % mode)
    _exec_rosserial_python(mode, argv)
    rospy.init_node("serial_node", argv=argv)
    try:
        params = BridgeParams.from_dict(rospy.get_param("~", {}))
    except ParamError as e:
        rospy.logfatal("serial_node: bad parameter: %s" % e)
        sys.exit(1)
    bridge = SerialBridge(params)
    rospy.on_shutdown(bridge.shutdown)
    bridge.spin()
