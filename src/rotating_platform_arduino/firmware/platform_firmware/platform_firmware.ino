// Rotating-platform firmware (Arduino Mega 2560): a rosserial node that drives the device's
// Dynamixel AX-12A through a 74LS241 half-duplex buffer on Serial1 (paper Sec. 3, SPEC Sec. 2).
//   subscribes platform/goal_angle (std_msgs/Float32, rad, base_link relative, clamped to the
//              servo range 0..300 deg, i.e. theta_p in [-150, +150] deg)
//   publishes  platform/joint_states (sensor_msgs/JointState, joint platform_joint, position rad from
//              Present Position, stamped with nh.now() when the position was read: rosserial's time
//              sync gives the host's clock) at 50 Hz
// Written against the standard ros_lib API: builds unchanged against a generated ros_lib.
#include <avr/sleep.h>
#include <ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float32.h>

#include "ax12.h"
#include "config.h"

static const float DEG_PER_RAD = 57.29577951f;

ros::NodeHandle nh;
sensor_msgs::JointState joint_msg;
char joint_name[] = "platform_joint";   // the URDF's revolute joint (INTERFACES.md)
char* joint_names[1] = {joint_name};
double joint_position[1] = {0.0};
ros::Publisher joint_pub("platform/joint_states", &joint_msg);
ax12::Driver servo(Serial1, AX12_DIR_PIN, AX12_TIMEOUT_US);

uint16_t goal_raw = SERVO_CENTER_RAW;   // held when the host link is lost
uint16_t speed_raw = 0;
bool goal_dirty = true;                 // goal/speed not yet acknowledged by the servo
bool torque_on = false;
bool params_loaded = false;
uint8_t servo_fails = 0;
bool servo_reported = false;
unsigned long last_poll_ms = 0;
unsigned long last_fail_log_ms = 0;
char log_buffer[64];

// theta_p (rad) -> raw goal, clamped to 0..SERVO_RAW_MAX (SPEC Sec. 2: clamped, never wrapped).
uint16_t angleToRaw(float angle_rad) {
  float raw = SERVO_CENTER_RAW + angle_rad * DEG_PER_RAD * (SERVO_STEPS / SERVO_RANGE_DEG);
  if (raw < 0.0f) return 0;
  if (raw > (float)SERVO_RAW_MAX) return SERVO_RAW_MAX;
  return (uint16_t)(raw + 0.5f);
}

// raw Present Position -> theta_p (rad)
float rawToAngle(uint16_t raw) {
  return ((float)raw - SERVO_CENTER_RAW) * (SERVO_RANGE_DEG / SERVO_STEPS) / DEG_PER_RAD;
}

// rad/s -> Moving Speed units (joint mode, 1..1023; 0 would mean "no speed control").
uint16_t speedToRaw(float speed_rad_s) {
  float units = speed_rad_s * (60.0f / 6.28318531f) / AX12_RPM_PER_UNIT;
  if (units < 1.0f) return 1;
  if (units > 1023.0f) return 1023;
  return (uint16_t)(units + 0.5f);
}

void onGoal(const std_msgs::Float32& msg) {
  if (msg.data != msg.data) {  // NaN
    nh.logwarn("platform/goal_angle: NaN rejected");
    return;
  }
  goal_raw = angleToRaw(msg.data);
  goal_dirty = true;
}

ros::Subscriber<std_msgs::Float32> goal_sub("platform/goal_angle", &onGoal);

void loadParams() {
  float speed = DEFAULT_SPEED_RAD_S;
  if (!nh.getParam(SPEED_PARAM, &speed, 1, PARAM_TIMEOUT_MS) || !(speed > 0.0f)) {
    speed = DEFAULT_SPEED_RAD_S;
    nh.logwarn("platform firmware: " SPEED_PARAM " unavailable, using the built-in default");
  }
  speed_raw = speedToRaw(speed);
  goal_dirty = true;
  params_loaded = true;
}

// Counts a failed transaction and reports through rosserial's log, at most every SERVO_FAIL_LOG_MS.
void servoFailed(ax12::Result r, unsigned long now) {
  if (servo_fails < 255) ++servo_fails;
  torque_on = false;
  goal_dirty = true;
  if (servo_fails >= SERVO_FAILS_BEFORE_LOG && now - last_fail_log_ms >= SERVO_FAIL_LOG_MS) {
    last_fail_log_ms = now;
    servo_reported = true;
    snprintf(log_buffer, sizeof(log_buffer), "AX-12A id %d not responding (error %d, %d tries), retrying",
             AX12_ID, (int)r, (int)servo_fails);
    nh.logerror(log_buffer);
  }
}

void servoAnswered() {
  if (servo_reported) nh.loginfo("AX-12A responding again");
  servo_reported = false;
  servo_fails = 0;
}

// Goal Position + Moving Speed to the servo; true when acknowledged.
bool sendGoal(unsigned long now) {
  ax12::Result r = servo.writeGoal(AX12_ID, goal_raw, speed_raw);
  if (r != ax12::OK) {
    servoFailed(r, now);
    return false;
  }
  goal_dirty = false;
  return true;
}

// One 50 Hz cycle: (re)enable torque, send a pending goal, read and publish Present Position.
void pollServo(unsigned long now) {
  ax12::Result r = ax12::OK;
  if (!torque_on) {
    const uint8_t on = 1;
    r = servo.write(AX12_ID, ax12::TORQUE_ENABLE, &on, 1);
    if (r != ax12::OK) return servoFailed(r, now);
    torque_on = true;
  }
  if (goal_dirty && !sendGoal(now)) return;
  uint16_t present = 0;
  r = servo.readPosition(AX12_ID, &present);
  if (r != ax12::OK) return servoFailed(r, now);
  joint_msg.header.stamp = nh.now();     // the status packet has just arrived: the time of this position
  servoAnswered();
  joint_position[0] = rawToAngle(present);
  joint_pub.publish(&joint_msg);
}

// Timers 1-5 are set up by the Arduino core for analogWrite(), which this sketch never uses:
// stop them (millis() runs on timer 0). Saves their overflow/compare events, most visibly in simavr.
void stopUnusedTimers() {
  TCCR1B = 0;
  TCCR2B = 0;
  TCCR3B = 0;
  TCCR4B = 0;
  TCCR5B = 0;
}

void setup() {
  stopUnusedTimers();
  speed_raw = speedToRaw(DEFAULT_SPEED_RAD_S);
  servo.begin(AX12_BAUD);
  nh.getHardware()->setBaud(ROSSERIAL_BAUD);
  nh.initNode();
  joint_msg.name_length = 1;
  joint_msg.name = joint_names;
  joint_msg.position_length = 1;
  joint_msg.position = joint_position;
  nh.advertise(joint_pub);
  nh.subscribe(goal_sub);
}

void loop() {
  nh.spinOnce();
  if (!nh.connected()) {
    params_loaded = false;  // a new host (or a restarted bridge) gets asked again
  } else if (!params_loaded) {
    loadParams();
  }
  unsigned long now = millis();
  if (goal_dirty && torque_on && servo_fails == 0) sendGoal(now);  // a new goal goes out at once
  if (now - last_poll_ms >= PUBLISH_PERIOD_MS) {
    last_poll_ms += PUBLISH_PERIOD_MS;
    if (now - last_poll_ms >= PUBLISH_PERIOD_MS) last_poll_ms = now;  // fell behind: no burst
    pollServo(now);
  }
#if IDLE_SLEEP
  set_sleep_mode(SLEEP_MODE_IDLE);  // any interrupt wakes: a host byte, the millis() timer, TX done
  sleep_mode();
#endif
}
