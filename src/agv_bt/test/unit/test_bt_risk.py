"""Risk attention (agv_bt.risk, issue 22): scores, the target it picks, the landmark phase's length."""
import math

import numpy as np
import py_trees
import pytest

from agv_apf_control.robot_tracker import RobotTracker
from agv_apf_control.virtual_robot import VirtualRobot
from agv_bt import behaviours as b
from agv_bt.inputs import DeviceSighting
from agv_bt.params import BtParams, SearchParams
from agv_bt.risk import OwnMotion, min_clearance_m, risk_scores
from agv_bt.tree import PerceptionTree
from agv_common.config import Segment, default_paths, load_robot, load_scenario

HW = load_robot(default_paths()["robot"])
LANDMARKS = load_scenario(default_paths()["scenario"]).landmarks.items
PARAMS = BtParams()
SMALL = ((0.02 ** 2, 0.0), (0.0, 0.02 ** 2))
OWN = (0.0, 0.0, 0.0)
FORWARD = OwnMotion(velocity_xy=(0.1, 0.0))          # this robot drives +x at 0.1 m/s


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def tracker():
    return RobotTracker(1, None, [4], PARAMS.tracker(HW))


def seen(tr, robot_id, xy_at, t0, t1, dt=0.1):
    """Sightings of ``robot_id`` at xy_at(t) from t0 to t1 (s)."""
    for k in range(int(round((t1 - t0) / dt)) + 1):
        t = t0 + k * dt
        tr.update(robot_id, *xy_at(t), np.asarray(SMALL), t)


def test_an_oncoming_robot_outranks_a_closer_static_one():
    tr = tracker()
    seen(tr, 4, lambda t: (0.0, 0.8), 0.0, 2.0)                   # static, 0.8 m to the left, behind us soon
    seen(tr, 2, lambda t: (2.2 - 0.1 * t, 0.3), 0.0, 2.0)         # head-on, 0.3 m off our line, 2 m ahead
    scores = risk_scores(OWN, FORWARD, tr, 2.0, PARAMS.risk)
    assert scores[2] > scores[4]
    assert min_clearance_m(OWN, FORWARD, tr, 2, 2.0, PARAMS.risk) < 0.5     # they meet within the horizon
    assert 0.8 - 2 * 0.02 < min_clearance_m(OWN, FORWARD, tr, 4, 2.0, PARAMS.risk) < 0.8   # 2 fused sigmas
    assert min_clearance_m(OWN, FORWARD, tr, 3, 2.0, PARAMS.risk) is None    # never seen


def test_staleness_and_uncertainty_raise_the_score():
    tr = tracker()
    seen(tr, 2, lambda t: (3.0, 2.0), 0.0, 1.0)
    fresh = risk_scores(OWN, OwnMotion(), tr, 1.0, PARAMS.risk)[2]
    later = risk_scores(OWN, OwnMotion(), tr, 4.0, PARAMS.risk)[2]
    assert later > fresh + 0.1 * 3.0          # staleness term plus its grown sigma


def test_a_robot_seen_once_far_away_is_bounded_by_its_reachable_set():
    """A new track's velocity std is the speed bound and its white-noise acceleration grows the
    position std by metres over the 8 s horizon: alone, that predicted a robot seen once 3.5 m away
    nearer than contact. It cannot have driven farther than v_max (age + tau)."""
    tr = tracker()
    tr.update(2, 3.5, 0.0, np.asarray(SMALL), 1.0)
    risk = PARAMS.risk
    end = tr.predict(2, 1.0 + risk.horizon_s)
    assert 3.5 - risk.n_sigma * end.sigma_m < 0.0                           # the Gaussian bound alone
    speed = PARAMS.tracker(HW).max_speed_m_s
    bound = 3.5 - speed * risk.horizon_s - risk.n_sigma * 0.02 * math.sqrt(2.0)   # floored sigma
    assert min_clearance_m(OWN, OwnMotion(), tr, 2, 1.0, risk) == pytest.approx(bound, abs=0.02)
    later = min_clearance_m(OWN, OwnMotion(), tr, 2, 4.0, risk)               # 3 s unseen: 0.75 m less
    assert later == pytest.approx(bound - 3.0 * speed, abs=0.02)


def test_own_motion_follows_the_virtual_leader_plan():
    plan = VirtualRobot([Segment(type="line", start=(0.0, 0.0, 0.0), end=(1.0, 0.0, 0.0), v_m_s=0.1)])
    motion = OwnMotion(plan, start_s=10.0, velocity_xy=(5.0, 5.0))
    assert motion.displacement(12.0, 4.0) == pytest.approx((0.4, 0.0))
    assert motion.displacement(18.0, 4.0) == pytest.approx((0.2, 0.0))      # the plan ends at x = 1
    assert OwnMotion(velocity_xy=(0.1, -0.1)).displacement(0.0, 2.0) == pytest.approx((0.2, -0.2))
    # before the start signal: the plan from its beginning at any time (not the EKF's zero velocity)
    waiting = OwnMotion(plan, velocity_xy=(0.0, 0.0))
    assert waiting.displacement(3.0, 4.0) == pytest.approx((0.4, 0.0))
    assert waiting.displacement(99.0, 4.0) == pytest.approx((0.4, 0.0))


def tree_with(policy, search=True, **overrides):
    params = BtParams(target_policy=policy, search=SearchParams(enabled=search), **overrides)
    tree = PerceptionTree(params, LANDMARKS, HW, robot_id=1, static_ids=[4])
    tree.inputs.set_pose(*OWN)
    tree.inputs.set_platform_angle(0.0)
    tree.inputs.set_own_motion(FORWARD)
    return tree


def servo_tick(tree, t):
    """One tick with the platform already where the previous tick sent it (a servo that keeps up)."""
    goal, _ = tree.inputs.outputs()
    if goal is not None:
        tree.inputs.set_platform_angle(goal)
    return tree.tick(t)


def sight(tree, robot_id, xy, t):
    distance = math.hypot(xy[0], xy[1])
    tree.inputs.add_sighting(DeviceSighting(robot_id, t, 0.0, distance, 0.0, xy, SMALL))


def target_after_landmarks(tree, sightings, until_s=12.0):
    """Tick at 10 Hz, feeding ``sightings(t)`` (id -> xy), until the tracking starts; its target id."""
    for k in range(int(until_s * 10)):
        t = k * 0.1
        for robot_id, xy in sightings(t).items():
            sight(tree, robot_id, xy, t)
        _, active = servo_tick(tree, t)
        if active == b.LOOK_CLOSEST_ROBOT:
            return tree.root.tip().target_id, t
    return None, None


def both_robots(t):
    return {4: (0.0, 0.8), 2: (2.2 - 0.1 * t, 0.3)} if t < 2.0 else {}


def test_the_risk_policy_looks_at_the_oncoming_robot_the_closest_policy_at_the_static_one():
    target, _ = target_after_landmarks(tree_with("risk"), both_robots)
    assert target == 2
    py_trees.blackboard.Blackboard.clear()
    target, t = target_after_landmarks(tree_with("closest"), both_robots)
    assert target == 4 and t == pytest.approx(5.0)          # the paper: 5 s of landmarks, then the closest


def test_landmark_phase_ends_when_the_ekf_is_good_and_holds_while_it_is_not():
    tree = tree_with("risk", search=False)
    tree.inputs.set_pose_sigma(0.005)                        # already well localized, nobody around
    actives = [servo_tick(tree, 0.1 * k)[1] for k in range(40)]
    assert actives.index(b.LOOK_STRAIGHT) == pytest.approx(20, abs=1)   # the 2 s minimum, then on
    py_trees.blackboard.Blackboard.clear()
    tree = tree_with("risk", search=False)
    tree.inputs.set_pose_sigma(0.05)                         # needs the landmarks: the full 5 s
    actives = [servo_tick(tree, 0.1 * k)[1] for k in range(60)]
    assert actives.index(b.LOOK_STRAIGHT) == pytest.approx(50, abs=1)
    py_trees.blackboard.Blackboard.clear()
    tree = tree_with("risk")                                 # with the search: nothing swept yet, so the
    tree.inputs.set_pose_sigma(0.05)                         # sectors ahead matter more after the minimum
    actives = [servo_tick(tree, 0.1 * k)[1] for k in range(60)]
    assert actives.index(b.LOOK_UNSEEN) == pytest.approx(20, abs=1)


def test_landmark_minimum_counts_from_the_platform_on_the_landmark():
    tree = tree_with("risk", search=False)
    tree.inputs.set_pose_sigma(0.005)                        # the EKF is happy: only the minimum holds
    tree.inputs.set_platform_angle(-2.0)                     # far from landmark 1's goal (about +1.5 rad)
    actives = []
    for k in range(60):
        if k == 10:                                          # the platform arrives after 1 s
            tree.inputs.set_platform_angle(tree.inputs.outputs()[0])
        actives.append(tree.tick(0.1 * k)[1])
    assert actives.index(b.LOOK_STRAIGHT) == pytest.approx(30, abs=1)   # 1 s of slew + the 2 s minimum


def test_landmark_phase_yields_to_a_robot_at_risk():
    tree = tree_with("risk", search=False)          # with it, the unswept sectors ahead come first (below)
    tree.inputs.set_pose_sigma(0.05)                         # the EKF would like the full 5 s
    target, t = target_after_landmarks(tree, lambda t: {2: (1.0, 0.1)} if t < 0.5 else {})
    assert target == 2 and t == pytest.approx(2.0, abs=0.11)


def test_the_search_sweeps_the_sectors_ahead_before_a_tracked_robot_nearby():
    """crossing_45_static: robot 2 started 0.92 m from moving robot 1, which it tracked, and a static
    robot stood unseen on its path 1.5 m ahead. The tracked robot outranked every sector for 20 s,
    so the static robot was first seen at 0.5 m. A sector never swept that this robot drives towards
    is due whatever the robots' scores (behaviours.sectors_due), so the search sweeps them first."""
    tree = tree_with("risk")
    tree.inputs.set_pose_sigma(0.05)
    actives = []
    for k in range(120):
        t = 0.1 * k
        sight(tree, 2, (0.35 + 0.05 * t, -0.85 + 0.05 * t), t)    # beside us, converging slowly
        actives.append(servo_tick(tree, t)[1])
    after = [a for a in actives if a != b.LOOK_LANDMARKS]
    assert after and after[0] == b.LOOK_UNSEEN


def test_a_static_robot_tracks_its_neighbour_before_any_first_sweep():
    """A static robot drives into nothing: no first-sweep priority, its sectors wait their turn by score."""
    params = BtParams(target_policy="risk", search=SearchParams(enabled=True))
    tree = PerceptionTree(params, LANDMARKS, HW, robot_id=4, static_ids=[4])
    tree.inputs.set_pose(*OWN)
    tree.inputs.set_platform_angle(0.0)
    tree.inputs.set_pose_sigma(0.05)
    actives = []
    for k in range(120):
        t = 0.1 * k
        sight(tree, 2, (0.35 + 0.05 * t, -0.85 + 0.05 * t), t)
        actives.append(servo_tick(tree, t)[1])
    after = [a for a in actives if a != b.LOOK_LANDMARKS]
    assert after and after[0] == b.LOOK_CLOSEST_ROBOT


def test_target_policy_is_validated():
    assert BtParams.from_dict({"target_policy": "closest"}).target_policy == "closest"
    from agv_common.config import ConfigError
    with pytest.raises(ConfigError, match="target_policy"):
        BtParams.from_dict({"target_policy": "nearest"})
    with pytest.raises(ConfigError, match="landmarks_min_duration_s"):
        BtParams.from_dict({"landmarks_min_duration_s": 6.0})


def reacquire_goals(policy):
    """Robot 2 seen 1 m ahead driving +y at 0.1 m/s for 0.8 s (in the landmark phase), then never again: the
    platform goals while the tracking phase turns back to it (reacquiring: 'turning to robot 2')."""
    tree = tree_with(policy, search=False)
    goals = []
    for k in range(150):
        t = 0.1 * k
        if t <= 0.8:
            sight(tree, 2, (1.0, -0.5 + 0.1 * t), t)
        goal, action = servo_tick(tree, t)
        if action == b.LOOK_CLOSEST_ROBOT and tree.root.tip().feedback_message.startswith("turning to robot 2"):
            goals.append(goal)
    return goals


def test_risk_reacquires_by_sweeping_across_the_predictions_uncertainty():
    swept, fixed = reacquire_goals("risk"), reacquire_goals("closest")
    assert len(swept) >= 10 and len(fixed) >= 10
    # closest (the paper + our turn-back): the last seen position, a constant angle from a robot standing still
    assert max(fixed) - min(fixed) < 1e-6
    # risk: around the tracker's prediction, back and forth (+-A, A = 2 stds 1.3 s after the last sighting)
    assert max(swept) - min(swept) > 0.5
    steps = [b2 - a for a, b2 in zip(swept, swept[1:])]
    assert sum(1 for a, b2 in zip(steps, steps[1:]) if a * b2 < 0) >= 3        # it turns back at least 3 times
    assert min(swept) < fixed[0] < max(swept)
    assert b.triangle_wave(0.5, 1.0) == pytest.approx(0.5) and b.triangle_wave(2.5, 1.0) == pytest.approx(-0.5)
    assert b.triangle_wave(4.25, 1.0) == pytest.approx(0.25) and b.triangle_wave(3.0, 0.0) == 0.0
    assert b.sweep_amplitude_rad(10.0, 1.0, PARAMS.reacquire) == PARAMS.reacquire.sweep_max_rad
    assert b.sweep_amplitude_rad(0.0, 1.0, PARAMS.reacquire) == 0.0


def follow(policy, seconds=12.0):
    """Robots 2 (ahead, left) and 3 (ahead, right) approach; both are seen in the first second, then the camera
    sees only the robot the tracking follows (a narrow view): the target at each tick of the tracking phases,
    and the times of the ticks that switched."""
    tree = tree_with(policy, search=False, track_switching=True)
    where = {2: lambda t: (1.6 - 0.1 * t, 0.4), 3: lambda t: (2.0 - 0.1 * t, -0.6)}
    targets, switches = [], []
    for k in range(int(seconds * 10)):
        t = 0.1 * k
        for robot_id, xy in where.items():
            if t < 1.0 or robot_id == tree.tracked_robot():
                sight(tree, robot_id, xy(t), t)
        _, active = servo_tick(tree, t)
        if active == b.LOOK_CLOSEST_ROBOT:
            if targets and targets[-1][0] == round(t - 0.1, 1) and targets[-1][1] != tree.tracked_robot():
                switches.append(round(t, 1))                     # another target within the same phase
            targets.append((round(t, 1), tree.tracked_robot()))
    return targets, switches


def test_risk_tracking_switches_to_a_second_threat_gone_stale_after_the_dwell():
    targets, switches = follow("risk")
    assert switches and {r for _, r in targets} == {2, 3}       # the camera takes turns on the two threats
    starts = [targets[0][0]] + switches
    assert all(b2 - a >= PARAMS.track_switch_dwell_s - 1e-6 for a, b2 in zip(starts, starts[1:]))
    py_trees.blackboard.Blackboard.clear()
    targets, switches = follow("closest")
    assert not switches                                         # the paper's tree keeps its target for the phase
