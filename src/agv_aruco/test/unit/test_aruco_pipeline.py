"""The whole pipeline on frames rendered by agv_sim.render (test dependency): devices, landmarks,
own and unknown markers, and a covariance that is neither over- nor grossly under-confident."""
import math

import numpy as np
import pytest

from agv_common.angles import angle_diff
from agv_common.transforms import make_T, relative2d, upright_face_rotation

from agv_aruco import landmarks
from agv_aruco.pipeline import VisionPipeline, estimate_for


def test_device_and_landmarks_in_one_frame(pipeline, renderer):
    obs, theta_p = (1.65, 1.2, math.pi / 2.0), 0.0
    robots = [(2, (1.25, 2.23, 0.4), 0.0), (3, (2.05, 2.23, 2.6), 0.3)]
    image = renderer.render_from_pose(obs, theta_p, robots, rng=np.random.default_rng(3))
    result = pipeline.process(image, renderer.K, renderer.D, theta_p, obs)
    assert sorted(d.robot_id for d in result.devices) == [2, 3]
    for robot_id, pose, _ in robots:
        est = estimate_for(result, robot_id)
        truth = relative2d(obs, pose)
        assert math.hypot(est.relative[0] - truth[0], est.relative[1] - truth[1]) < 0.03
        assert est.heading_valid and abs(math.degrees(angle_diff(est.relative[2], truth[2]))) < 8.0
        assert math.hypot(est.global_pose[0] - pose[0], est.global_pose[1] - pose[1]) < 0.03
    assert sorted(lm.landmark_id for lm in result.landmarks) == [2, 3]
    for lm in result.landmarks:
        assert math.hypot(lm.robot_pose[0] - obs[0], lm.robot_pose[1] - obs[1]) < 0.03
        assert abs(math.degrees(angle_diff(lm.robot_pose[2], obs[2]))) < 1.5


def test_rigid_method_on_the_same_frame(pipeline, renderer):
    obs, theta_p, other = (1.0, 1.0, 0.0), 0.3, (2.2, 1.45, 2.2)
    image = renderer.render_from_pose(obs, theta_p, [(2, other, -0.4)], rng=np.random.default_rng(5))
    est = estimate_for(pipeline.process(image, renderer.K, renderer.D, theta_p, None, method="rigid"), 2)
    truth = relative2d(obs, other)
    assert est.method == "rigid" and est.global_pose is None
    assert math.hypot(est.relative[0] - truth[0], est.relative[1] - truth[1]) < 0.02
    assert abs(math.degrees(angle_diff(est.relative[2], truth[2]))) < 5.0


def test_own_and_unknown_markers_are_ignored_and_counted(params, hardware, scenario, renderer):
    """Robot 2 looks at robot 1's device with robot 2's own pipeline configured as robot 1 (so the
    markers are 'own'), and at a free-standing marker 900 that no robot or landmark owns."""
    from agv_sim.render import CameraRenderer
    T_wall = make_T(upright_face_rotation(math.pi), (2.0, 0.2, 0.3))
    r = CameraRenderer(hardware, scenario, wall_markers=[(900, T_wall, 0.08)])
    obs = (0.8, 0.0, 0.0)
    image = r.render_from_pose(obs, 0.0, [(1, (1.5, 0.0, 0.0), 0.0)], rng=np.random.default_rng(1))
    own = VisionPipeline(params, 1, hardware, scenario)
    result = own.process(image, r.K, r.D, 0.0, None)
    assert result.devices == []
    assert result.rejections.get("own_marker", 0) >= 1
    assert result.rejections.get("unknown_marker", 0) == 1
    other = VisionPipeline(params, 3, hardware, scenario).process(image, r.K, r.D, 0.0, None)
    assert [d.robot_id for d in other.devices] == [1]


def test_nothing_in_view_gives_empty_arrays(pipeline, renderer):
    image = renderer.render_from_pose((2.0, 1.0, -math.pi / 2), 0.0, [], rng=np.random.default_rng(0))
    result = pipeline.process(image, renderer.K, renderer.D, 0.0, None)
    assert result.devices == [] and result.landmarks == []


CHI2_P90 = {1: 2.706, 2: 4.605, 3: 6.251}


def nees_p90_ratio(d2, dof):
    """90 % quantile of squared normalized errors over the chi-square one (1 = calibrated)."""
    return float(np.percentile(d2, 90)) / CHI2_P90[dof]


@pytest.mark.parametrize("method", ["paper", "rigid"])
def test_device_covariance_is_not_over_confident(method, pipeline, fresh_renderer):
    """On rendered frames (another seed than the calibration) 90 % of the position errors fall
    inside about the 90 % ellipse: the ratio stays in [0.3, 2] (not over-confident, not useless)."""
    renderer = fresh_renderer
    rng = np.random.default_rng(11)
    pos, head = [], []
    for _ in range(40):
        obs = (1.0, 1.0, rng.uniform(-math.pi, math.pi))
        dist, ray = rng.uniform(0.6, 2.8), obs[2] + rng.uniform(-0.3, 0.3)
        other = (obs[0] + dist * math.cos(ray), obs[1] + dist * math.sin(ray), rng.uniform(-math.pi, math.pi))
        image = renderer.render_from_pose(obs, 0.0, [(2, other, 0.0)], rng=rng)
        est = estimate_for(pipeline.process(image, renderer.K, renderer.D, 0.0, None, method=method), 2)
        if est is None:
            continue
        truth = relative2d(obs, other)
        e = np.array([est.relative[0] - truth[0], est.relative[1] - truth[1]])
        pos.append(float(e @ np.linalg.solve(est.covariance[:2, :2], e)))
        if est.heading_valid:
            head.append(angle_diff(est.relative[2], truth[2]) ** 2 / est.covariance[2, 2])
    assert len(pos) >= 30 and len(head) >= 25
    # the fitted model (before covariance.<model>.inflation, README "Covariance check") is calibrated
    # on these frames; the inflated one is wider by k^2 in NEES
    k2 = getattr(pipeline.params.covariance, "device_" + method).inflation ** 2
    assert 0.3 < k2 * nees_p90_ratio(pos, 2) < 2.0
    assert 0.3 < k2 * nees_p90_ratio(head, 1) < 2.0


def test_landmark_covariance_is_realistic(pipeline, fresh_renderer, scenario):
    renderer = fresh_renderer
    rng = np.random.default_rng(12)
    pos, head, full = [], [], []
    for _ in range(40):
        lm = scenario.landmarks.items[int(rng.integers(5))]
        dist, ray = rng.uniform(1.0, 2.5), lm.normal_yaw + rng.uniform(-0.6, 0.6)
        x, y = lm.x + dist * math.cos(ray), lm.y + dist * math.sin(ray)
        obs = (x, y, math.atan2(lm.y - y, lm.x - x) + rng.uniform(-0.1, 0.1))
        image = renderer.render_from_pose(obs, 0.0, [], rng=rng)
        for est in pipeline.process(image, renderer.K, renderer.D, 0.0, None).landmarks:
            if est.landmark_id == lm.id:
                e = np.array([est.robot_pose[0] - obs[0], est.robot_pose[1] - obs[1],
                              angle_diff(est.robot_pose[2], obs[2])])
                full.append(float(e @ np.linalg.solve(est.covariance, e)))
                pos.append(float(e[:2] @ np.linalg.solve(est.covariance[:2, :2], e[:2])))
                head.append(e[2] ** 2 / est.covariance[2, 2])
    assert len(pos) >= 30
    # heading and lateral position are correlated (rotation about the diamond): the 3-DOF NEES is
    # the calibrated figure; the marginals must not be over-confident
    k2 = pipeline.params.covariance.landmark.inflation ** 2      # as in the device test above
    assert 0.3 < k2 * nees_p90_ratio(full, 3) < 2.0
    assert k2 * nees_p90_ratio(pos, 2) < 2.0 and k2 * nees_p90_ratio(head, 1) < 2.0


def test_landmark_fix_at_the_start_pose_is_consistent_and_correlated(params, hardware, scenario,
                                                                    fresh_renderer):
    """Robot 1 at its start pose (0.5, 1.2, 0) sees landmark 1 almost head-on: the diamond's rotation
    is poorly seen there and moves the fix along a circle around it. The covariance must say so:
    heading sigma wider than for an oblique diamond, x and theta correlated (lever ~1.8 m), and the
    3-DOF NEES calibrated (it was ~14 with the position and heading taken as independent)."""
    renderer = fresh_renderer
    pipeline = VisionPipeline(params, 1, hardware, scenario)
    rng = np.random.default_rng(21)
    obs, nees, sig = (0.5, 1.2, 0.0), [], {}
    for theta_p in np.linspace(1.2, 1.8, 21):
        image = renderer.render_from_pose(obs, theta_p, [], rng=rng)
        for est in pipeline.process(image, renderer.K, renderer.D, theta_p, None).landmarks:
            e = np.array([est.robot_pose[0] - obs[0], est.robot_pose[1] - obs[1],
                          angle_diff(est.robot_pose[2], obs[2])])
            assert abs(math.degrees(e[2])) < 2.0
            nees.append(float(e @ np.linalg.solve(est.covariance, e)))
            c = est.covariance
            sig.setdefault(est.landmark_id, []).append(math.sqrt(c[2, 2]))
            if est.landmark_id == 1:
                assert c[0, 2] / math.sqrt(c[0, 0] * c[2, 2]) > 0.9       # x moves with theta: lever 1.8 m
    assert len(sig.get(1, [])) >= 10 and len(sig.get(2, [])) >= 5
    assert np.median(sig[1]) > 1.5 * np.median(sig[2])                    # head-on vs 35 deg off the normal
    assert nees_p90_ratio(nees, 3) < 1.5


# Robot 3's true pose in a make_experiment bag (placement noise included): static, it sees
# landmark 4 head-on from 0.9 m and landmarks 2/3 obliquely while its platform sweeps.
ROBOT3_TRUE_POSE = (2.72905, 2.12264, math.radians(-177.2697))


@pytest.mark.parametrize("noisy", [False, True])
def test_no_per_landmark_heading_bias_at_robot3s_static_pose(params, hardware, scenario, fresh_renderer, noisy):
    """The EKF's gate lock-outs of robot 3 looked like a ~2 deg bias of the head-on landmark 4. Rendered
    at its true pose, every landmark's fix is within 0.25 deg and within its claimed heading sigma
    (measured: landmark 4 -0.14..+0.08 deg noise-free, sigma 0.22 deg; landmarks 2/3 within 0.1 deg,
    sigma 0.12-0.16 deg), and landmark 4's mean error over the head-on sweep is below 0.1 deg: the
    fixes at rest agree with each other and with the truth (landmark 4 was the right one)."""
    renderer = fresh_renderer
    pipeline = VisionPipeline(params, 3, hardware, scenario)
    rng = np.random.default_rng(31) if noisy else None
    errors = {}
    for theta_p_deg in (-95, -90, -85, -80, -75, -65, -60, -50, -45, -40):
        theta_p = math.radians(theta_p_deg)
        image = renderer.render_from_pose(ROBOT3_TRUE_POSE, theta_p, [], rng=rng)
        for est in pipeline.process(image, renderer.K, renderer.D, theta_p, None).landmarks:
            e = angle_diff(est.robot_pose[2], ROBOT3_TRUE_POSE[2])
            assert abs(math.degrees(e)) < 0.25
            assert abs(e) < 1.2 * math.sqrt(est.covariance[2, 2])
            errors.setdefault(est.landmark_id, []).append(e)
    assert len(errors.get(4, [])) == 5 and len(errors.get(3, [])) >= 3 and len(errors.get(2, [])) >= 3
    assert abs(math.degrees(np.mean(errors[4]))) < 0.1


def test_a_turning_platform_widens_the_landmark_fix(params, hardware, scenario, fresh_renderer):
    """make experiment: with the platform turning at ~3 rad/s, robot 3's landmark fixes were 1.6-7 deg
    off (platform angles stamped on arrival: the angle taken for the image is some 10-40 ms old) with a
    claimed heading sigma of 0.12-0.16 deg, so the EKF took them and then gated out the right ones.
    Rendered at theta_p, processed with theta_p - 0.03 rad (10 ms at 3 rad/s): the error is that offset,
    the theta_p sigma (3 rad/s x timing.angle_latency_s) makes it consistent, d pose / d theta_p is the
    pose's real change, and sigma 0 leaves the covariance as it was."""
    renderer = fresh_renderer
    pipeline = VisionPipeline(params, 3, hardware, scenario)
    theta_p, lag = math.radians(-60.0), 0.03
    image = renderer.render_from_pose(ROBOT3_TRUE_POSE, theta_p, [], rng=None)
    K, D = renderer.K, renderer.D
    plain = {e.landmark_id: e for e in pipeline.process(image, K, D, theta_p - lag, None).landmarks}
    zero = {e.landmark_id: e for e in pipeline.process(image, K, D, theta_p - lag, None,
                                                       theta_p_sigma_rad=0.0).landmarks}
    sigma = 3.0 * params.timing.angle_latency_s
    wide = {e.landmark_id: e for e in pipeline.process(image, K, D, theta_p - lag, None,
                                                       theta_p_sigma_rad=sigma).landmarks}
    est = wide[3]
    e = np.array([est.robot_pose[0] - ROBOT3_TRUE_POSE[0], est.robot_pose[1] - ROBOT3_TRUE_POSE[1],
                  angle_diff(est.robot_pose[2], ROBOT3_TRUE_POSE[2])])
    assert abs(e[2] - lag) < 0.003                                  # the heading is off by the lag
    assert float(e @ np.linalg.solve(plain[3].covariance, e)) > 100.0   # claimed sigma 0.12 deg: absurd
    assert float(e @ np.linalg.solve(est.covariance, e)) < 3.0          # widened: consistent
    assert math.sqrt(est.covariance[2, 2]) > 0.9 * sigma
    np.testing.assert_array_equal(zero[3].covariance, plain[3].covariance)
    J = landmarks.platform_angle_jacobian(est.T_camera_landmark, scenario.landmarks.items[2], theta_p - lag,
                                          hardware)
    assert abs(J[2] + 1.0) < 1e-3
    step = {e.landmark_id: e for e in pipeline.process(image, K, D, theta_p - lag + 0.01, None).landmarks}[3]
    moved = np.array(step.robot_pose[:2]) - np.array(est.robot_pose[:2])
    np.testing.assert_allclose(moved, 0.01 * J[:2], atol=2e-5)
