"""The node adapter's message conversion (no master needed)."""
import math

import numpy as np

from agv_aruco import ros_node
from agv_aruco.devices import DeviceEstimate, FaceObservation
from agv_aruco.landmarks import LandmarkEstimate
from agv_aruco.markers import MarkerPose


def _estimate(global_pose):
    pose = MarkerPose(12, np.zeros((4, 2)), 321.0, np.eye(3), np.array([0.1, 0.0, 1.0]), 0.2, 0.9, True)
    face = FaceObservation(pose, None, np.array([0.1, 0.02, 1.05]), 0.3)
    cov = np.diag([1e-4, 4e-4, 1e-2])
    return DeviceEstimate(2, "paper", np.array([0.1, 0.02, 1.05]), math.atan2(0.1, 1.05), (1.1, -0.1, 0.5), True,
                          cov, 1.06, 321.0, 0.2, [face], global_pose)


def test_device_msg_fields():
    msg = ros_node.device_msg(_estimate((2.0, 3.0, 0.1)))
    assert msg.robot_id == 2 and msg.method == "paper" and msg.heading_valid
    assert (msg.relative.x, msg.relative.y, msg.relative.theta) == (1.1, -0.1, 0.5)
    assert (msg.global_.x, msg.global_.y) == (2.0, 3.0)
    assert list(msg.covariance) == [1e-4, 0, 0, 0, 4e-4, 0, 0, 0, 1e-2]
    assert msg.markers[0].id == 12 and msg.markers[0].ambiguous and abs(msg.markers[0].area_px - 321.0) < 1e-3
    assert abs(msg.bearing - math.atan2(0.1, 1.05)) < 1e-6


def test_device_msg_global_nan_without_ekf():
    msg = ros_node.device_msg(_estimate(None))
    assert math.isnan(msg.global_.x) and math.isnan(msg.global_.theta)


def test_landmark_msg_fields():
    est = LandmarkEstimate(3, (1.0, 2.0, 1.5), np.eye(3) * 1e-4, 1.7, 0.3, np.eye(4), np.zeros((4, 2)))
    msg = ros_node.landmark_msg(est)
    assert msg.landmark_id == 3 and (msg.robot_pose.x, msg.robot_pose.theta) == (1.0, 1.5)
    assert abs(msg.distance - 1.7) < 1e-6 and len(msg.covariance) == 9


def test_landmark_pose_msg_is_the_fix_with_its_covariance_at_x_y_yaw():
    """aruco/landmark_poses (PoseWithCovarianceStamped): rviz and robot_localization read x, y, yaw and the
    3 x 3 covariance at rows/columns 0, 1, 5; z, roll, pitch carry the unobserved variance."""
    cov = np.array([[1e-4, 2e-5, 0.0], [2e-5, 4e-4, 3e-5], [0.0, 3e-5, 1e-2]])
    est = LandmarkEstimate(3, (1.0, 2.0, 1.5), cov, 1.7, 0.3, np.eye(4), np.zeros((4, 2)))
    msg = ros_node.landmark_pose_msg(est, 12.5, "map")
    assert msg.header.frame_id == "map" and msg.header.stamp == 12.5
    q = msg.pose.pose.orientation
    assert (msg.pose.pose.position.x, msg.pose.pose.position.y) == (1.0, 2.0)
    assert abs(2.0 * math.atan2(q.z, q.w) - 1.5) < 1e-9 and q.x == q.y == 0.0
    full = np.asarray(msg.pose.covariance).reshape(6, 6)
    assert np.allclose(full[np.ix_((0, 1, 5), (0, 1, 5))], cov)
    assert full[2, 2] == full[3, 3] == full[4, 4] == ros_node.UNOBSERVED_VARIANCE_M2
    assert full[0, 2] == 0.0 and full[5, 3] == 0.0


def test_on_image_counts_any_exception_and_keeps_running(params, monkeypatch):
    """aruco_node's per-frame guard: whatever a frame raises is counted and logged (throttled), the
    callback returns normally."""
    import collections
    from agv_aruco.imaging import ImageError
    logged = []
    monkeypatch.setattr(ros_node.rospy, "logwarn", lambda text: logged.append((params.timing.log_throttle_s, text)))
    monkeypatch.setattr(ros_node.rospy, "get_time", lambda: 0.0)
    node = object.__new__(ros_node.ArucoNode)
    node.params, node.counts, node.refused = params, collections.Counter(), collections.Counter()
    node.health, node.warned = ros_node.diagnostics.NodeHealth(lambda: 0.0), {}
    errors = iter([np.linalg.LinAlgError("SVD did not converge"), ImageError("bad size"), KeyError("x")])

    def failing(msg):
        raise next(errors)

    node.process = failing
    for _ in range(3):
        node.on_image(None)
    assert node.counts == {"internal_error": 2, "bad_image": 1} == node.refused   # refused inputs: WARN
    # throttled per reason: the second internal_error within log_throttle_s is counted, not logged;
    # the bad_image in between is logged (one kind of bad input does not hide another)
    assert len(logged) == 2
    assert "LinAlgError: SVD did not converge" in logged[0][1] and "bad_image" in logged[1][1]
