"""Detection of devices at 2.5-3 m (10-12 px markers) and the landmark covariance's inflation (issue 19)."""
import dataclasses
import math
import os
import sys

import numpy as np

from agv_common.angles import angle_diff
from agv_common.device import device_faces
from agv_common.transforms import relative2d

from agv_aruco.pipeline import VisionPipeline, estimate_for

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
import run_bench  # noqa: E402  (the vision bench's device cases)

OTHER = 2


def _with_detector(params, **changes):
    return dataclasses.replace(params, detector=dataclasses.replace(params.detector, **changes))


def test_bit_reading_keys_reach_opencv(params, hardware, scenario):
    changed = _with_detector(params, bit_margin_per_cell=0.3, bit_pixels_per_cell=6, error_correction_rate=0.2)
    det = VisionPipeline(changed, 1, hardware, scenario).detector.getDetectorParameters()
    assert math.isclose(det.perspectiveRemoveIgnoredMarginPerCell, 0.3, abs_tol=1e-6)
    assert det.perspectiveRemovePixelPerCell == 6
    assert math.isclose(det.errorCorrectionRate, 0.2, abs_tol=1e-6)


def test_far_devices_are_found_with_the_bit_margin(params, hardware, scenario, fresh_renderer):
    """Devices 2.5-3 m away (bench geometry, agv_sim's default noise): with aruco.yaml's bit margin the
    device is found in clearly more frames than with OpenCV's 0.13 (which keeps 0 of 4 px per cell),
    and no marker is read with an id that is not in the frame."""
    renderer = fresh_renderer
    assert params.detector.bit_margin_per_cell >= 0.25
    params = run_bench.without_roi(params)      # unrelated frames: each scanned whole, as in the bench
    pipes = {"yaml": VisionPipeline(params, 1, hardware, scenario),
             "opencv": VisionPipeline(_with_detector(params, bit_margin_per_cell=0.13), 1, hardware, scenario)}
    own = {f.marker_id for f in device_faces(OTHER, hardware)}
    landmark_ids = {m for lm in scenario.landmarks.items for m in lm.marker_ids}
    found = {k: 0 for k in pipes}
    frames = 0
    rng = np.random.default_rng(21)
    while frames < 60:
        obs, theta_p, other, other_tp = run_bench.device_case(rng)
        if math.hypot(*relative2d(obs, other)[:2]) < 2.5:
            continue
        frames += 1
        image = renderer.render_from_pose(obs, theta_p, [(OTHER, other, other_tp)], rng=rng)
        for name, pipe in pipes.items():
            result = pipe.process(image, renderer.K, renderer.D, theta_p, obs, method="paper")
            found[name] += estimate_for(result, OTHER) is not None
            assert set(result.marker_ids) <= own | landmark_ids
    assert found["yaml"] >= found["opencv"] + 3
    assert found["yaml"] >= 0.85 * frames


def test_far_landmark_fixes_under_another_camera_response_are_inside_their_2_sigma(params, hardware, scenario,
                                                                                   fresh_renderer):
    """Landmark fixes 2.5-3 m away on frames with gamma 1.6 / contrast 0.75 (a response the model was not
    fitted on; the bench's worst landmark condition): at least 90 % of the errors lie in the claimed
    covariance's 2-sigma region (3-DOF NEES below the chi-square 95.45 % point) with aruco.yaml's
    covariance.landmark.inflation."""
    renderer = fresh_renderer
    pipe = VisionPipeline(run_bench.without_roi(params), 1, hardware, scenario)
    rng = np.random.default_rng(19)
    nees, frames = [], 0
    while frames < 150:
        lm, obs, theta_p, dist = run_bench.landmark_case(rng, scenario.landmarks.items)
        if dist < 2.5:
            continue
        frames += 1
        image = run_bench.gamma_contrast(renderer.render_from_pose(obs, theta_p, [], rng=rng))
        for est in pipe.process(image, renderer.K, renderer.D, theta_p, None).landmarks:
            if est.landmark_id == lm.id:
                e = np.array([est.robot_pose[0] - obs[0], est.robot_pose[1] - obs[1],
                              angle_diff(est.robot_pose[2], obs[2])])
                nees.append(float(e @ np.linalg.solve(est.covariance, e)))
    nees = np.array(nees)
    assert len(nees) >= 100
    assert np.mean(nees <= run_bench.CHI2_2SIGMA[3]) >= 0.9
