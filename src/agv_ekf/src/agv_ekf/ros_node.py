"""ekf_node: ROS adapter of the EKF (the only module of agv_ekf importing rospy or messages).

Subscribes (relative): wheel_ticks (agv_msgs/WheelTicks), aruco/landmarks
(agv_msgs/LandmarkObservationArray), set_pose (geometry_msgs/PoseWithCovarianceStamped),
platform/joint_states (servo feedback: the servo confirmation of the lock-out recovery).
Publishes: ekf/odom (nav_msgs/Odometry, one per accepted wheel_ticks reading, i.e. 50 Hz),
TF map -> robotN/odom and robotN/odom -> robotN/base_link, /diagnostics (diagnostic_updater:
rates, stale inputs, rejections by reason, covariance, lock-out state).
Parameters: private ones from config/ekf.yaml; `robot` (robot.yaml), `robot_id`, `/scenario`;
`~plausibility` (agv_common.plausibility.Tolerances keys, optional: stamp window, arena margin, sizes).
"""
import math
import threading
import time

import diagnostic_updater
import numpy as np
import rospy
import tf2_ros
from dynamic_reconfigure.server import Server as ReconfigureServer
from geometry_msgs.msg import PoseWithCovarianceStamped, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from agv_common import diagnostics, platform_joint, plausibility, schema
from agv_common.config import ConfigError, pop_frames, robot_from_dict, robot_name, scenario_from_dict
from agv_common.transforms import POSE_INDEX, TWIST_INDEX, covariance6, pose3_covariance, quaternion_from_yaw
from agv_ekf import encoders
from agv_ekf.cfg import EkfConfig
from agv_ekf.filter import ACCEPTED, RECOVERED
from agv_ekf.models import OMEGA, THETA, V, X, Y
from agv_ekf.params import EkfParams, ParamsError, drive_from_robot, ekf_params_from_dict, retune
from agv_ekf.pipeline import EkfPipeline, LandmarkFix
from agv_msgs.msg import LandmarkObservationArray, WheelTicks

class _VectorServer(ReconfigureServer):
    """dynamic_reconfigure has scalar parameters only: the vector key ``~process_noise_density`` is one
    entry per element there (``process_noise_density_v``...) and stays one list on the parameter server
    (the key ekf.yaml and the start-up checks know), read and written through agv_common.schema's
    fold/unfold (overrides the server's two parameter-server copies, dynamic_reconfigure 1.7)."""

    def _copy_from_parameter_server(self):
        values = {key: rospy.get_param(self.ns + key) for key in schema.tunables(EkfParams)
                  if rospy.has_param(self.ns + key)}
        self.config.update(schema.unfold_entries(EkfParams, values))

    def _copy_to_parameter_server(self):
        for key, value in schema.fold_entries(EkfParams, self.config).items():
            rospy.set_param(self.ns + key, value)


class EkfNode:
    def __init__(self):
        private = dict(rospy.get_param("~", {}))
        tolerances = plausibility.tolerances_from_dict(private.pop("plausibility", {}))   # agv_common's keys
        self.frames = pop_frames(private, int(rospy.get_param("robot_id")))                # agv_common's keys
        self.params = ekf_params_from_dict(private)
        self._source = private      # what self.params came from (retune)
        hardware = robot_from_dict(rospy.get_param("robot"))
        self.name = robot_name(int(rospy.get_param("robot_id")))
        initial_pose, landmark_ids, scenario = None, None, None
        if rospy.has_param("/scenario") or self.params.init_from == "scenario":
            scenario = scenario_from_dict(rospy.get_param("/scenario"))
            landmark_ids = [lm.id for lm in scenario.landmarks.items]
            initial_pose = scenario.robot(int(rospy.get_param("robot_id"))).initial_pose
        bounds = plausibility.bounds_from(hardware, scenario, tolerances)
        namespace = rospy.get_namespace()
        self.pipeline = EkfPipeline(self.params, drive_from_robot(hardware), initial_pose, landmark_ids, bounds,
                                    plausibility.resolve_names(self.params.wheel_ticks_publishers, namespace),
                                    plausibility.resolve_names(self.params.joint_states_publishers, namespace),
                                    plausibility.resolve_names(self.params.landmarks_publishers, namespace),
                                    self.frames.map)
        self.lock = threading.Lock()
        self.last_published_s = None
        self.last_clock_s = None
        self.log_limiter = plausibility.Rejections(rospy.logwarn, time.monotonic, self.params.log_throttle_s)
        self.odom_pub = rospy.Publisher("ekf/odom", Odometry, queue_size=10)
        self.tf = tf2_ros.TransformBroadcaster()
        self.health = diagnostics.NodeHealth(rospy.get_time, {"wheel_ticks": 0.5})
        self.updater = diagnostic_updater.Updater()
        self.updater.setHardwareID(self.name)
        self.updater.add("estimate", self.diagnose)
        rospy.Subscriber("wheel_ticks", WheelTicks, self.on_ticks, queue_size=50)
        rospy.Subscriber("aruco/landmarks", LandmarkObservationArray, self.on_landmarks, queue_size=20)
        rospy.Subscriber("set_pose", PoseWithCovarianceStamped, self.on_set_pose, queue_size=2)
        rospy.Subscriber(platform_joint.TOPIC, JointState, self.on_joint_state, queue_size=50)
        rospy.Timer(rospy.Duration(self.params.diagnostics_period_s), lambda _e: self.updater.force_update())
        rospy.Timer(rospy.Duration(0.02), self.on_due)   # held readings (stamped ahead of the clock) come due
        self.reconfigure = _VectorServer(EkfConfig, self.on_reconfigure)
        rospy.loginfo("ekf: %s, init_from %s, frames %s -> %s -> %s", self.name, self.params.init_from,
                      self.frames.map, self.frames.odom, self.frames.base)

    # ------------------------------------------------------------------ callbacks

    def on_reconfigure(self, config, _level):
        """dynamic_reconfigure callback: the tunable values (gate_chi2, landmark_covariance_scale) checked by
        ``retune`` and swapped into the running filter, its state kept; a refused change answers the old values."""
        changes = schema.fold_entries(EkfParams, {key: config[key] for key in EkfConfig.defaults})   # Ekf.cfg
        try:
            params, source, changed = retune(self._source, changes)
        except ParamsError as err:
            rospy.logwarn("ekf: reconfigure refused, old values kept: %s", err)
            config.update(schema.unfold_entries(EkfParams, self._source))
            return config
        if changed:
            with self.lock:
                self.params, self._source = params, source
                self.pipeline.retune(params)
            rospy.loginfo("ekf: reconfigured %s (state kept)", ", ".join(
                "%s %s -> %s" % (key, old, new) for key, (old, new) in sorted(changed.items())))
        return config

    def warn(self, what, detail):
        """A rejected input: WARN, at most once per input and reason every log_throttle_s (docs/DEVELOPING.md,
        log levels); the counts are the pipeline's (diagnostics)."""
        reason, _, rest = str(detail).partition(": ")
        self.log_limiter.reject("ekf: " + what, reason, rest or reason)

    def warn_recovery(self, landmark_id, consensus, pose_before):
        """Every recovery is logged (they need >= recovery_min_fixes fixes each, so they cannot flood)."""
        rospy.logwarn("ekf: gate lock-out: %d gated-out fixes of %d landmarks over %.2f s (newest landmark %d) "
                      "agree, pose re-initialised from (%.3f, %.3f, %.1f deg) to (%.3f, %.3f, %.1f deg); "
                      "recoveries so far: %d", consensus.n_fixes, consensus.n_landmarks, consensus.span_s, landmark_id,
                      pose_before[0], pose_before[1], math.degrees(pose_before[2]), consensus.pose[0],
                      consensus.pose[1], math.degrees(consensus.pose[2]), self.pipeline.counters["landmark_recovered"])

    def check_clock(self):
        """Restart the filter when ROS time jumps back by more than history_s (simulation restarted)."""
        now = rospy.get_time()
        if self.last_clock_s is not None and now < self.last_clock_s - self.params.history_s:
            rospy.logwarn("ekf: time jumped back from %.3f to %.3f s: starting over", self.last_clock_s, now)
            self.pipeline.restart()
            self.last_published_s = None
        self.last_clock_s = now

    def on_ticks(self, msg):
        try:
            self.health.received("wheel_ticks")
            t_s = msg.header.stamp.to_sec()
            caller = getattr(msg, "_connection_header", {}).get("callerid")
            with self.lock:
                self.check_clock()
                produced = self.pipeline.due(rospy.get_time())
                result = self.pipeline.on_ticks(t_s if t_s > 0.0 else float("nan"), msg.left, msg.right,
                                                now_s=rospy.get_time(), caller=caller)
                output = self.pipeline.output() if produced or result.status == encoders.OK else None
            if result.status in encoders.REJECTIONS:
                self.warn("wheel_ticks", "%s: %s" % (result.status, result.detail))
            if output is not None:
                self.publish(output)
        except Exception as err:  # a node never crashes on input
            self.warn("wheel_ticks", "%s: %s" % (type(err).__name__, err))

    def on_due(self, _event=None):
        """Process held readings the clock has passed (they arrived stamped ahead of it)."""
        try:
            with self.lock:
                output = self.pipeline.output() if self.pipeline.due(rospy.get_time()) else None
            if output is not None:
                self.publish(output)
        except Exception as err:
            self.warn("wheel_ticks", "%s: %s" % (type(err).__name__, err))

    def on_joint_state(self, msg):
        try:
            self.health.received(platform_joint.TOPIC)
            angle = platform_joint.angle_from(msg.name, msg.position)
            if isinstance(angle, str) or msg.header.stamp.is_zero():
                return   # no angle, or no stamp: cannot confirm an image's instant (aruco counts these)
            caller = getattr(msg, "_connection_header", {}).get("callerid")
            with self.lock:
                why = self.pipeline.on_joint_state(msg.header.stamp.to_sec(), angle, rospy.get_time(), caller)
            if why is not None:
                self.warn(platform_joint.TOPIC, why)
        except Exception as err:
            self.warn(platform_joint.TOPIC, "%s: %s" % (type(err).__name__, err))

    def on_landmarks(self, msg):
        try:
            self.health.received("aruco/landmarks")
            caller = getattr(msg, "_connection_header", {}).get("callerid")
            if len(msg.observations) > self.pipeline.tolerances.max_array_length:   # not even converted
                with self.lock:
                    self.pipeline.on_landmarks(0.0, msg.observations, "", caller=caller)
                self.warn("aruco/landmarks", "%d observations in one message" % len(msg.observations))
                return
            fixes = [LandmarkFix(int(o.landmark_id), (o.robot_pose.x, o.robot_pose.y, o.robot_pose.theta),
                                 tuple(o.covariance)) for o in msg.observations]
            with self.lock:
                statuses = self.pipeline.on_landmarks(msg.header.stamp.to_sec(), fixes, msg.header.frame_id,
                                                      now_s=rospy.get_time(), caller=caller)
                last_recovery = self.pipeline.localizer.last_recovery
            for fix, status in zip(fixes, statuses):
                if status == RECOVERED:
                    self.warn_recovery(fix.landmark_id, *last_recovery)
                elif status != ACCEPTED:
                    self.warn("landmark %d" % fix.landmark_id, status)
        except Exception as err:
            self.warn("aruco/landmarks", "%s: %s" % (type(err).__name__, err))

    def on_set_pose(self, msg):
        try:
            self.health.received("set_pose")
            q, p = msg.pose.pose.orientation, msg.pose.pose.position
            with self.lock:
                why = self.pipeline.on_set_pose(msg.header.stamp.to_sec(), (p.x, p.y), (q.x, q.y, q.z, q.w),
                                                pose3_covariance(msg.pose.covariance), now_s=rospy.get_time())
            if why is None:
                rospy.loginfo("ekf: set_pose to (%.3f, %.3f) m, quaternion (%.3f, %.3f, %.3f, %.3f)",
                              p.x, p.y, q.x, q.y, q.z, q.w)
            else:
                self.warn("set_pose", why)
        except Exception as err:
            self.warn("set_pose", "%s: %s" % (type(err).__name__, err))

    # ------------------------------------------------------------------ outputs

    def publish(self, out):
        if self.last_published_s is not None and out.t_s <= self.last_published_s:
            return   # TF refuses repeated stamps
        self.last_published_s = out.t_s
        stamp = rospy.Time.from_sec(out.t_s)
        odom = Odometry()
        odom.header.stamp = stamp
        odom.header.frame_id = self.frames.map
        odom.child_frame_id = self.frames.base
        odom.pose.pose.position.x, odom.pose.pose.position.y = out.x[X], out.x[Y]
        self._set_yaw(odom.pose.pose.orientation, out.x[THETA])
        odom.pose.covariance = covariance6(out.P[np.ix_((X, Y, THETA), (X, Y, THETA))], POSE_INDEX,
                                           self.params.unobserved_variance)
        odom.twist.twist.linear.x, odom.twist.twist.angular.z = out.x[V], out.x[OMEGA]
        odom.twist.covariance = covariance6(out.P[np.ix_((V, OMEGA), (V, OMEGA))], TWIST_INDEX,
                                            self.params.unobserved_variance)
        self.odom_pub.publish(odom)
        self.health.sent("ekf/odom")
        self.tf.sendTransform([self._transform(stamp, self.frames.map, self.frames.odom, out.map_to_odom),
                               self._transform(stamp, self.frames.odom, self.frames.base, out.odom_pose)])

    @staticmethod
    def _set_yaw(orientation, yaw):
        orientation.x, orientation.y, orientation.z, orientation.w = quaternion_from_yaw(yaw)

    def _transform(self, stamp, parent, child, pose):
        t = TransformStamped()
        t.header.stamp = stamp
        t.header.frame_id = parent
        t.child_frame_id = child
        t.transform.translation.x, t.transform.translation.y = pose[0], pose[1]
        self._set_yaw(t.transform.rotation, pose[2])
        return t

    def diagnose(self, stat):
        """The diagnostic_updater task: rates, stale inputs, rejections (agv_common.diagnostics), the
        covariance and the lock-out state (gated-out fixes waiting, recoveries)."""
        with self.lock:
            counters = dict(self.pipeline.counters)
            output = self.pipeline.output()
            mahalanobis = self.pipeline.localizer.last_mahalanobis_sq
            gated_waiting = len(self.pipeline.localizer.lockout)
            held = len(self.pipeline.tick_hold)
        report = self.health.report(diagnostics.rejection_counters(counters))
        if output is None:
            report.worse(diagnostics.WARN, "not initialised (init_from %s)" % self.params.init_from)
        else:
            report.add("std_x_m", math.sqrt(output.P[X, X]))
            report.add("std_y_m", math.sqrt(output.P[Y, Y]))
            report.add("std_theta_rad", math.sqrt(output.P[THETA, THETA]))
        lockout = "gating: %d gated-out fixes kept for the recovery" % gated_waiting if gated_waiting else "tracking"
        if gated_waiting >= self.params.recovery_min_fixes:
            report.worse(diagnostics.WARN, "gate lock-out: %d fixes gated out, recovery pending" % gated_waiting)
        report.add("lockout_state", lockout)
        report.add("recoveries", counters.get("landmark_recovered", 0))
        report.add("recoveries_servo_confirmed", counters.get("landmark_recovered_servo_confirmed", 0))
        report.add("last_landmark_mahalanobis_sq", mahalanobis)
        report.add("ticks_held_now", held)
        report.add("rejected_total", sum(diagnostics.rejection_counters(counters).values()))
        for key in ("landmark_accepted", "ticks_accepted", "ticks_held", "set_pose_accepted", "resets",
                    "time_jumps", "landmark_servo_confirmed", "landmark_out_of_sequence"):
            report.add(key, counters.get(key, 0))
        stat.summary(report.level, report.message)
        for key, value in report.values:
            stat.add(key, value)
        return stat


def main():
    rospy.init_node("ekf")
    try:
        EkfNode()
    except (ParamsError, ConfigError, KeyError, ValueError) as err:
        rospy.logfatal("ekf: cannot start: %s", err)
        raise SystemExit(1) from err
    rospy.spin()
