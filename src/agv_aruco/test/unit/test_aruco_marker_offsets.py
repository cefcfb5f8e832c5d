"""The paper method (Eqs. 10-18) on a device whose printed markers sit off their faces: with
robot.yaml's calibrated ``device.marker_offsets`` the detector turns each marker's pose into its
nominal face's before the centre and the heading, so both come back to the accuracy of a perfect
device; without them the heading carries the placement's rotation errors."""
import dataclasses
import math

import numpy as np

from agv_common import device
from agv_common.angles import angle_diff
from agv_common.transforms import relative2d

from agv_aruco.pipeline import VisionPipeline, estimate_for

# markers glued 2 mm and 2-3 deg off (about the vertical axis: what the heading of Eq. 18 reads)
OFFSETS = {11: (0.002, -0.001, 0.0, 0.01, 0.05, 0.02), 12: (-0.002, 0.0, 0.0, -0.01, -0.04, 0.0),
           13: (0.0, 0.002, 0.0, 0.0, 0.045, -0.02), 14: (0.001, 0.0, 0.0, 0.02, -0.05, 0.01),
           15: (-0.001, 0.001, 0.0, 0.0, 0.04, 0.0), 16: (0.0, -0.002, 0.0, -0.02, -0.045, 0.01)}


def _heading_errors(params, hardware, scenario, truth_hw, detector_hw, observer_hw=None):
    """Paper-method heading errors of robot 2 (markers as in ``truth_hw``) seen by robot 1 from 36
    bearings; robot 1's camera is ``observer_hw``'s (its mount and servo zero; default
    ``detector_hw``), its detector knows ``detector_hw``."""
    from agv_sim.render import CameraRenderer
    renderer = CameraRenderer(observer_hw or detector_hw, scenario, hardware_by_robot={2: truth_hw})
    pipeline = VisionPipeline(params, 1, detector_hw, scenario)
    rng = np.random.default_rng(5)
    errors = []
    for k in range(36):
        other = (2.0, 1.5, 0.3)
        ray = math.radians(10.0 * k)
        obs = (other[0] + 0.6 * math.cos(ray), other[1] + 0.6 * math.sin(ray), ray + math.pi)
        image = renderer.render_from_pose(obs, 0.0, [(2, other, 0.0)], rng=rng)
        est = estimate_for(pipeline.process(image, renderer.K, renderer.D, 0.0, None, method="paper"), 2)
        if est is not None and est.heading_valid:
            errors.append(abs(angle_diff(est.relative[2], relative2d(obs, other)[2])))
    return np.array(errors)


def test_paper_heading_uses_the_calibrated_marker_placement(params, hardware, scenario):
    table = tuple(sorted(OFFSETS.items()))
    truth = dataclasses.replace(hardware, marker_offsets=table)
    nominal = _heading_errors(params, hardware, scenario, truth, hardware)
    calibrated = _heading_errors(params, hardware, scenario, truth, truth)
    perfect = _heading_errors(params, hardware, scenario, hardware, hardware)
    print("heading error median nominal %.4f calibrated %.4f perfect %.4f rad" % (
        np.median(nominal), np.median(calibrated), np.median(perfect)))
    assert len(calibrated) >= 30 and len(nominal) >= 30
    assert np.median(nominal) > 0.03                         # the placement errors are real
    assert np.median(calibrated) < max(1.5 * np.median(perfect), 0.01)


def test_nominal_face_pose_undoes_the_placement():
    from agv_aruco.devices import nominal_face_pose
    from agv_aruco.markers import MarkerPose
    from agv_common import config
    hw = dataclasses.replace(config.load_robot(config.default_paths()["robot"]),
                             marker_offsets=((14, OFFSETS[14]),))
    face = {f.marker_id: f for f in device.device_faces(2, hw)}[14]
    T_cam_face = device.marker_offset_T((0.1, 0.0, 0.5, 0.2, 2.9, 0.1))      # any nominal face pose
    T_cam_marker = T_cam_face @ face.T_face_marker
    pose = MarkerPose(14, np.zeros((4, 2)), 1.0, T_cam_marker[:3, :3], T_cam_marker[:3, 3], 0.1, 0.2, False)
    got = nominal_face_pose(pose, face)
    assert np.allclose(got.R, T_cam_face[:3, :3]) and np.allclose(got.t, T_cam_face[:3, 3])
    assert got.R_second is None


def test_paper_heading_uses_the_calibrated_camera_chain(params, hardware, scenario):
    """The observer's camera turned on its platform by a mount yaw and a servo zero (both calibrated,
    in robot.yaml): the heading of Eq. 18 is read in the camera, so it must be turned into base_link
    by the calibrated chain (T_base_camera), as the centre is; the closed form's "+ theta_p" alone
    leaves the whole camera yaw in every heading."""
    chain = dataclasses.replace(hardware, camera=dataclasses.replace(hardware.camera, mount_rpy_rad=(0.0, 0.0, 0.02)),
                                servo=dataclasses.replace(hardware.servo, zero_offset_rad=0.015))
    calibrated = _heading_errors(params, hardware, scenario, hardware, chain)
    nominal = _heading_errors(params, hardware, scenario, hardware, hardware, observer_hw=chain)
    perfect = _heading_errors(params, hardware, scenario, hardware, hardware)
    print("heading error median nominal %.4f calibrated chain %.4f perfect %.4f rad" % (
        np.median(nominal), np.median(calibrated), np.median(perfect)))
    assert len(calibrated) >= 30 and len(nominal) >= 30
    assert np.median(nominal) > 0.025                        # the camera's yaw (0.035 rad) is real
    assert np.median(calibrated) < max(1.5 * np.median(perfect), 0.01)
