"""Issue 2: every agv_msgs message survives serialize -> deserialize with its values intact."""
import io
import math

import pytest
import rospy
from agv_msgs import msg as M
from geometry_msgs.msg import Point, Pose2D

ALL = ["WheelTicks", "MarkerObservation", "DeviceDetection", "DeviceDetectionArray", "LandmarkObservation",
       "LandmarkObservationArray", "ControlState"]


def _marker(k):
    return M.MarkerObservation(id=10 + k, area_px=1234.5, center=Point(0.1 * k, -0.2, 1.5), pitch=0.25,
                               reprojection_error_px=0.75, ambiguous=bool(k % 2))


def _detection(k):
    return M.DeviceDetection(robot_id=k, method="paper", center_camera=Point(0.3, 0.0, 1.2), bearing=-0.125,
                             relative=Pose2D(1.0, 0.5, 0.25), heading_valid=True, global_=Pose2D(2.0, 1.5, -3.0),
                             covariance=[float(i) for i in range(9)], markers=[_marker(0), _marker(1)])


def samples():
    stamp = rospy.Time(12, 345000000)
    ticks = M.WheelTicks(left=-2147483648, right=2147483647)
    ticks.header.stamp, ticks.header.frame_id = stamp, "robot1/base_link"
    devices = M.DeviceDetectionArray(detections=[_detection(2), _detection(3)])
    devices.header.stamp, devices.header.frame_id = stamp, "robot1/base_link"
    landmark = M.LandmarkObservation(landmark_id=4, robot_pose=Pose2D(1.25, 2.0, math.pi / 2),
                                     covariance=[0.01 * i for i in range(9)], distance=1.75,
                                     reprojection_error_px=0.5)
    landmarks = M.LandmarkObservationArray(observations=[landmark, landmark])
    landmarks.header.stamp, landmarks.header.frame_id = stamp, "map"
    state = M.ControlState(virtual_pose=Pose2D(1, 2, 3), estimate=Pose2D(1.5, 2.5, -3), e_x=0.1, e_y=-0.2,
                           e_theta=0.3, apf_x=-1.5, apf_y=2.5, v=0.05, omega=-0.125, active_obstacles=[3, -1])
    return {"WheelTicks": ticks, "MarkerObservation": _marker(5), "DeviceDetection": _detection(7),
            "DeviceDetectionArray": devices, "LandmarkObservation": landmark,
            "LandmarkObservationArray": landmarks, "ControlState": state}


def _roundtrip(message):
    buf = io.BytesIO()
    message.serialize(buf)
    out = type(message)()
    out.deserialize(buf.getvalue())
    return out, len(buf.getvalue())


def test_every_message_of_the_package_is_covered():
    names = sorted(n for n in dir(M) if not n.startswith("_") and isinstance(getattr(M, n), type)
                   and hasattr(getattr(M, n), "_md5sum"))
    assert names == sorted(ALL)


@pytest.mark.parametrize("name", ALL)
def test_roundtrip_keeps_every_field(name):
    message = samples()[name]
    out, size = _roundtrip(message)
    assert size > 0
    assert out == message      # genpy compares every slot, recursively
    assert out._type == "agv_msgs/" + name


def test_float32_fields_are_float32_and_int32_wraps_are_kept():
    out, _ = _roundtrip(samples()["MarkerObservation"])
    assert out.pitch == 0.25 and out.area_px == pytest.approx(1234.5)
    ticks, _ = _roundtrip(samples()["WheelTicks"])
    assert (ticks.left, ticks.right) == (-2147483648, 2147483647)
    assert ticks.header.stamp == rospy.Time(12, 345000000)
    dev, _ = _roundtrip(samples()["DeviceDetectionArray"])
    assert dev.detections[1].global_.theta == -3.0 and list(dev.detections[0].covariance) == list(range(9))
