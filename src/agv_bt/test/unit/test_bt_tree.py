"""The tree of the paper's Fig. 2 (SPEC Sec. 11), ticked at 10 Hz by a fake clock, tick by tick."""
import math

import py_trees
import pytest

from agv_bt import behaviours as b
from agv_bt.inputs import AngleHistory, DeviceSighting
from agv_bt.params import BtParams
from agv_bt.tree import PerceptionTree, create_root
from agv_common.config import default_paths, load_robot, load_scenario

HW = load_robot(default_paths()["robot"])
LANDMARKS = load_scenario(default_paths()["scenario"]).landmarks.items
POSE = (0.5, 1.2, 0.0)                      # robot 1's start: landmark 1 is the squarest
LANDMARK_1_RAD = math.atan2(1.8, 0.1)
TICK_S = 0.1


class FakeClock:
    """Integer ticks of 0.1 s: time never drifts, and no test sleeps."""

    def __init__(self):
        self.ticks = 0

    @property
    def now_s(self):
        return self.ticks * TICK_S


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def make_tree(**overrides):
    """The paper's tree: target_policy closest unless overridden (risk: test_bt_risk.py)."""
    tree = PerceptionTree(BtParams(**dict({"target_policy": "closest"}, **overrides)), LANDMARKS, HW)
    tree.inputs.set_pose(*POSE)
    tree.inputs.set_platform_angle(0.0)
    return tree


def run(tree, clock, seconds, robots=lambda t: {}, positions=None):
    """Tick for ``seconds``; ``robots(t)`` gives {robot_id: (bearing, distance)} seen at t, and
    ``positions`` {robot_id: (x, y)} their map positions (else unknown)."""
    log = []
    positions = positions or {}
    for _ in range(int(round(seconds / TICK_S))):
        t = clock.now_s
        for rid, (bearing, distance) in robots(t).items():
            tree.inputs.add_sighting(DeviceSighting(rid, t, bearing, distance, 0.5, positions.get(rid)))
        goal, active = tree.tick(t)
        log.append((round(t, 3), active, goal))
        clock.ticks += 1
    return log


def phases(log):
    """[(name, first t, last t)] of consecutive runs of the same active action."""
    out = []
    for t, active, _ in log:
        if out and out[-1][0] == active:
            out[-1][2] = t
        else:
            out.append([active, t, t])
    return [tuple(p) for p in out]


def test_py_trees_is_the_pinned_2_2_line_with_the_api_in_use():
    assert py_trees.version.__version__.startswith("2.2.")
    for name in ("Sequence", "Selector"):
        assert "memory" in getattr(py_trees.composites, name).__init__.__code__.co_varnames
    assert "num_success" in py_trees.decorators.Repeat.__init__.__code__.co_varnames
    assert callable(py_trees.blackboard.Client.register_key)
    assert hasattr(py_trees.common.Access, "READ") and hasattr(py_trees.common.Access, "WRITE")
    assert callable(py_trees.display.ascii_tree) and callable(py_trees.display.dot_tree)


def test_tree_is_the_one_of_fig_2():
    root = create_root(BtParams(target_policy="closest"), LANDMARKS, HW)
    assert root.name == "Root" and isinstance(root, py_trees.decorators.Repeat)
    seq1 = root.children[0]
    assert isinstance(seq1, py_trees.composites.Sequence) and seq1.memory
    assert [c.name for c in seq1.children] == [b.LOOK_LANDMARKS, "Fallback"]
    fallback = seq1.children[1]
    assert isinstance(fallback, py_trees.composites.Selector)
    assert [[g.name for g in c.children] for c in fallback.children] == [
        [b.ROBOT_DETECTED, b.LOOK_CLOSEST_ROBOT], [b.NO_ROBOT_DETECTED, b.LOOK_STRAIGHT]]
    text = py_trees.display.ascii_tree(root)
    assert text.index("Look towards Landmarks") < text.index("Fallback") < text.index("Look straight")


def test_risk_tree_adds_the_search_branch_first_in_the_fallback():
    for params, search in ((BtParams(), True), (BtParams.from_dict({"search": {"enabled": False}}), False)):
        fallback = create_root(params, LANDMARKS, HW).children[0].children[1]
        names = [[g.name for g in c.children] for c in fallback.children]
        paper = [[b.ROBOT_DETECTED, b.LOOK_CLOSEST_ROBOT], [b.NO_ROBOT_DETECTED, b.LOOK_STRAIGHT]]
        assert names == ([[b.UNSEEN_AT_RISK, b.LOOK_UNSEEN]] if search else []) + paper
        assert all(c.memory for c in fallback.children)


def test_cycle_without_robots_landmarks_then_straight_then_landmarks():
    tree, clock = make_tree(), FakeClock()
    log = run(tree, clock, 20.3)
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_STRAIGHT, 5.0, 9.9),
                           (b.LOOK_LANDMARKS, 10.0, 14.9), (b.LOOK_STRAIGHT, 15.0, 19.9),
                           (b.LOOK_LANDMARKS, 20.0, 20.2)]
    for t, active, goal in log:
        expected = LANDMARK_1_RAD if active == b.LOOK_LANDMARKS else 0.0
        assert goal == pytest.approx(expected, abs=1e-9), t


def test_cycle_with_a_robot_tracks_it_then_landmarks_again():
    tree, clock = make_tree(), FakeClock()
    log = run(tree, clock, 15.3, robots=lambda t: {4: (0.2, 0.8)})
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_CLOSEST_ROBOT, 5.0, 9.9),
                           (b.LOOK_LANDMARKS, 10.0, 14.9), (b.LOOK_CLOSEST_ROBOT, 15.0, 15.2)]
    tracking = [goal for t, active, goal in log if active == b.LOOK_CLOSEST_ROBOT]
    # first PID step: theta_p at the image (0.5) - kp * bearing, no integral yet
    assert tracking[0] == pytest.approx(0.5 - 0.8 * 0.2)
    # |e| = 0.2 > integral band: P only, the same absolute goal every tick (not accumulated)
    assert tracking[20] == pytest.approx(0.5 - 0.8 * 0.2)


def test_closest_of_two_robots_is_tracked():
    tree, clock = make_tree(), FakeClock()
    log = run(tree, clock, 5.5, robots=lambda t: {3: (0.05, 1.5), 4: (-0.05, 0.9)})
    track = [(t, goal) for t, active, goal in log if active == b.LOOK_CLOSEST_ROBOT]
    assert track[0][1] == pytest.approx(0.5 + 0.8 * 0.05)            # robot 4 (0.9 m), bearing -0.05
    assert tree.root.tip().feedback_message.startswith("tracking robot 4")


def test_robot_lost_mid_track_goes_to_the_straight_branch():
    tree, clock = make_tree(), FakeClock()
    log = run(tree, clock, 14.5, robots=lambda t: {4: (0.1, 1.0)} if t <= 7.0 + 1e-9 else {})
    # last seen at 7.0; lost when more than 1.0 s old, i.e. at 8.1; then 5 s straight
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_CLOSEST_ROBOT, 5.0, 8.0),
                           (b.LOOK_STRAIGHT, 8.1, 13.0), (b.LOOK_LANDMARKS, 13.1, 14.4)]
    assert all(goal == 0.0 for t, active, goal in log if active == b.LOOK_STRAIGHT)


def test_lost_while_another_robot_is_seen_restarts_at_landmarks():
    """Neither branch holds (Robot Detected = 1 for the other robot, the tracked one lost): Fig. 2
    then fails the Fallback and the root starts again with the landmarks."""
    def seen(t):
        robots = {3: (0.3, 2.0)}
        if t <= 6.0 + 1e-9:
            robots[4] = (0.1, 1.0)
        return robots
    tree, clock = make_tree(), FakeClock()
    log = run(tree, clock, 7.5, robots=seen)
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_CLOSEST_ROBOT, 5.0, 7.0),
                           (b.LOOK_LANDMARKS, 7.1, 7.4)]
    assert [g for t, a, g in log if t == 7.1] == [pytest.approx(LANDMARK_1_RAD)]   # fresh goal, same tick


def test_robot_seen_longer_ago_than_the_memory_goes_straight():
    tree, clock = make_tree(), FakeClock()
    tree.inputs.add_sighting(DeviceSighting(2, -5.5, 0.0, 1.0, 0.0, (1.5, 1.2)))   # 10.5 s old at the decision
    log = run(tree, clock, 5.3)
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_STRAIGHT, 5.0, 5.2)]


def test_robot_remembered_out_of_view_is_turned_to_then_tracked():
    """Robot 4 was seen at t = 1 at (1.5, 0.2) in map; at the decision (t = 5) the camera looks at
    the wall, so the platform first turns to where it was, the robot is seen again at t = 5.5
    and the PID takes over."""
    def seen(t):
        if abs(t - 1.0) < 1e-9 or t >= 5.5 - 1e-9:
            return {4: (0.1, 1.0)}
        return {}
    tree, clock = make_tree(), FakeClock()
    log = []
    for _ in range(80):
        t = clock.now_s
        for rid, (bearing, distance) in seen(t).items():
            tree.inputs.add_sighting(DeviceSighting(rid, t, bearing, distance, 0.5, (1.5, 0.2)))
        goal, active = tree.tick(t)
        log.append((round(t, 3), active, goal))
        clock.ticks += 1
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_CLOSEST_ROBOT, 5.0, 7.9)]
    turn = [g for t, a, g in log if 5.0 <= t < 5.5]
    assert turn == [pytest.approx(math.atan2(0.2 - 1.2, 1.5 - 0.5), abs=1e-9)] * 5   # azimuth of (1.5, 0.2)
    pid = [g for t, a, g in log if t >= 5.5]
    assert pid[0] == pytest.approx(0.5 - 0.8 * 0.1)                  # the PID once it is seen again


def test_remembered_robot_not_found_again_is_forgotten_and_straight_follows():
    tree, clock = make_tree(), FakeClock()
    tree.inputs.add_sighting(DeviceSighting(4, 1.0, 0.1, 1.0, 0.5, (1.5, 0.2)))
    log = run(tree, clock, 8.5)
    # turns to it for reacquire_timeout_s = 2 s (5.0 .. 7.0), then FAILURE: forgotten, so "Robot Detected = 0"
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_CLOSEST_ROBOT, 5.0, 7.0),
                           (b.LOOK_STRAIGHT, 7.1, 8.4)]
    assert tree.inputs.client.get("lost") == {4: 1.0}
    # a newer sighting of the same robot (at 8.5) makes it count again at the next decision (17.1)
    tree.inputs.add_sighting(DeviceSighting(4, clock.now_s, 0.1, 1.0, 0.5, (1.5, 0.2)))
    log = run(tree, clock, 9.0)
    assert phases(log) == [(b.LOOK_STRAIGHT, 8.5, 12.0), (b.LOOK_LANDMARKS, 12.1, 17.0),
                           (b.LOOK_CLOSEST_ROBOT, 17.1, 17.4)]


def test_closest_is_judged_from_the_remembered_map_positions():
    tree, clock = make_tree(), FakeClock()
    tree.inputs.add_sighting(DeviceSighting(2, 2.0, 0.0, 0.5, 0.0, (3.0, 1.2)))   # 2.5 m away now
    tree.inputs.add_sighting(DeviceSighting(3, 2.0, 0.0, 3.0, 0.0, (1.0, 1.2)))   # 0.5 m away now
    log = run(tree, clock, 5.2)
    assert tree.root.tip().name == b.LOOK_CLOSEST_ROBOT
    assert tree.root.tip().feedback_message.startswith("turning to robot 3")
    assert log[-1][2] == pytest.approx(0.0, abs=1e-9)                      # (1.0, 1.2) is straight ahead


def test_found_robot_gone_for_the_lost_timeout_fails_without_reacquiring():
    """Once seen in this action, a gap of robot_lost_timeout_s is a loss even with time left to reacquire."""
    tree, clock = make_tree(), FakeClock()
    log = run(tree, clock, 7.0, robots=lambda t: {4: (0.1, 1.0)} if t <= 5.2 + 1e-9 else {}, positions={4: (1.5, 1.0)})
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_CLOSEST_ROBOT, 5.0, 6.2), (b.LOOK_STRAIGHT, 6.3, 6.9)]


def test_durations_come_from_params():
    tree, clock = make_tree(landmarks_duration_s=1.0, straight_duration_s=2.0), FakeClock()
    log = run(tree, clock, 4.5)
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 0.9), (b.LOOK_STRAIGHT, 1.0, 2.9), (b.LOOK_LANDMARKS, 3.0, 3.9),
                           (b.LOOK_STRAIGHT, 4.0, 4.4)]


def test_without_pose_the_platform_holds_its_angle():
    tree = PerceptionTree(BtParams(), LANDMARKS, HW)
    tree.inputs.set_platform_angle(0.3)
    assert tree.tick(0.0) == (pytest.approx(0.3), b.LOOK_LANDMARKS)


def test_no_landmark_in_range_aims_at_the_nearest_clamped_in_the_papers_tree():
    tree = PerceptionTree(BtParams(target_policy="closest"), LANDMARKS, HW)
    tree.inputs.set_pose(2.0, 0.2, -math.pi / 2)          # back to the wall: all landmarks behind
    goal, _ = tree.tick(0.0)
    assert abs(goal) == pytest.approx(math.radians(150.0) - 0.05)
    # landmark 3 (x = 2.0) is nearest, straight behind: the angle is +-pi, clamped either side
    assert "nearest (3)" in tree.root.tip().feedback_message


def test_with_the_risk_policy_a_landmark_phase_with_nothing_to_see_ends_at_once():
    side = 3 * 0.12                                        # the paper scenario's diamonds
    for pose in ((2.0, 0.2, -math.pi / 2), (2.0, 2.63, math.pi / 2)):   # all behind; facing the wall 0.37 m away
        tree = PerceptionTree(BtParams(target_policy="risk"), LANDMARKS, HW, diamond_side_m=side)
        tree.inputs.set_pose(*pose)
        _, action = tree.tick(0.0)
        assert action != b.LOOK_LANDMARKS                  # the fallback already acts in the same tick
    tree = PerceptionTree(BtParams(target_policy="risk"), LANDMARKS, HW, diamond_side_m=side)
    tree.inputs.set_pose(2.0, 1.5, math.pi / 2)            # 1.5 m from the wall: landmark 3 fits the image
    assert tree.tick(0.0)[1] == b.LOOK_LANDMARKS


def test_bad_inputs_are_rejected_not_stored():
    tree = make_tree()
    assert not tree.inputs.set_pose(float("nan"), 0.0, 0.0)
    assert not tree.inputs.set_platform_angle(float("inf"))
    assert not tree.inputs.add_sighting(DeviceSighting(2, 0.0, float("nan"), 1.0))
    assert not tree.inputs.add_sighting(DeviceSighting(2, 0.0, 0.1, 1.0, 0.0, (float("nan"), 1.0)))
    assert tree.tick(0.0) == (pytest.approx(LANDMARK_1_RAD), b.LOOK_LANDMARKS)   # the good pose is kept


def test_older_sighting_does_not_replace_a_newer_one():
    tree = make_tree()
    tree.inputs.add_sighting(DeviceSighting(2, 2.0, 0.1, 1.0))
    tree.inputs.add_sighting(DeviceSighting(2, 1.0, 0.3, 1.0))
    assert tree.inputs.client.get("sightings")[2].bearing_rad == 0.1


def test_angle_history_interpolates_and_forgets():
    h = AngleHistory(max_age_s=1.0)
    assert h.at(0.0) is None
    for k in range(30):
        h.add(0.1 * k, 0.2 * k)
    assert h.at(2.05) == pytest.approx(4.1)
    assert h.at(10.0) == pytest.approx(5.8)                 # after the newest: the newest
    assert h.stamps[0] >= 2.9 - 1.0 - 1e-9                  # older than max_age dropped
    h.add(0.5, 1.0)                                          # time went back: start over
    assert h.stamps == [0.5] and h.at(3.0) == 1.0


def test_time_going_back_restarts_the_cycle_and_forgets_robots():
    tree, clock = make_tree(), FakeClock()
    clock.ticks = 1000                                         # t = 100 s
    run(tree, clock, 6.0, robots=lambda t: {4: (0.1, 1.0)})
    assert tree.root.tip().name == b.LOOK_CLOSEST_ROBOT
    clock.ticks = 0                                            # the simulation restarted
    log = run(tree, clock, 5.3)
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 4.9), (b.LOOK_STRAIGHT, 5.0, 5.2)]


def test_retune_changes_phase_lengths_and_pid_gains_keeping_the_running_phase():
    """dynamic_reconfigure (PerceptionTree.retune): the running landmark phase keeps its start and ends at
    its new length; the next phases take theirs; a new kp acts from the next detection on."""
    import dataclasses
    tree, clock = make_tree(), FakeClock()
    log = run(tree, clock, 2.5)
    tree.retune(dataclasses.replace(tree.params, landmarks_duration_s=3.0, straight_duration_s=1.0))
    log += run(tree, clock, 2.5)
    assert phases(log) == [(b.LOOK_LANDMARKS, 0.0, 2.9), (b.LOOK_STRAIGHT, 3.0, 3.9), (b.LOOK_LANDMARKS, 4.0, 4.9)]
    tree, clock = make_tree(), FakeClock()
    log = run(tree, clock, 6.0, robots=lambda t: {4: (0.2, 0.8)})
    assert log[-1][1] == b.LOOK_CLOSEST_ROBOT and log[-1][2] == pytest.approx(0.5 - 0.8 * 0.2)
    tree.retune(dataclasses.replace(tree.params, pid=dataclasses.replace(tree.params.pid, kp=0.4)))
    log = run(tree, clock, 1.0, robots=lambda t: {4: (0.2, 0.8)})
    assert all(active == b.LOOK_CLOSEST_ROBOT for _, active, _ in log)     # the same tracking phase goes on
    assert log[-1][2] == pytest.approx(0.5 - 0.4 * 0.2)
