"""World state exchange, contacts, lock-step time and the per-robot hardware core."""
import math

import numpy as np
import pytest


from agv_sim.hardware import ANGLE, CAMERA, TICKS, Schedule, SimRobot
from agv_sim.params import SimParams, SimParamError, sim_params_from_dict
from agv_sim.world import (Contacts, Lockstep, RobotState, decode_states, encode_states, extrapolate,
                           pacing_delay_s)


def test_states_round_trip_and_bad_rows_are_rejected():
    states = [RobotState(1, 2.5, 0.1, 0.2, 0.3, 0.05, -0.1, 0.4, 0.2), RobotState(3, 2.5, 1.0, 2.0, -3.0)]
    assert decode_states(encode_states(states)) == states
    data = encode_states(states)
    with pytest.raises(ValueError):
        decode_states(data[:-1])
    data[3] = float("nan")
    with pytest.raises(ValueError):
        decode_states(data)
    with pytest.raises(ValueError):
        decode_states([0.0] + encode_states(states)[1:11])       # robot id 0


def test_extrapolation_moves_on_then_holds():
    s = RobotState(2, 10.0, 1.0, 1.0, 0.0, v=0.1, omega=0.0, theta_p=0.2, omega_p=1.0)
    pose, theta_p = extrapolate(s, 10.2, 0.5)
    assert pose[0] == pytest.approx(1.02) and theta_p == pytest.approx(0.4)
    pose, theta_p = extrapolate(s, 20.0, 0.5)
    assert pose[0] == pytest.approx(1.05) and theta_p == pytest.approx(0.7)
    pose, _ = extrapolate(s, 9.0, 0.5)                             # never backwards
    assert pose[0] == pytest.approx(1.0)


def test_robot_contacts_are_counted_once_and_separated(scenario):
    contacts = Contacts(scenario.arena, {1: 0.2, 2: 0.2}, margin_m=0.0, release_m=0.01)
    a, b = RobotState(1, 0.0, 1.0, 1.0, 0.0), RobotState(2, 0.0, 1.39, 1.0, 0.0)
    pushes, events = contacts.update([a, b], 0.0)
    assert events == [(0.0, 1, 2)] and contacts.count == 1
    assert pushes[1] == pytest.approx((-0.005, 0.0)) and pushes[2] == pytest.approx((0.005, 0.0))
    a.x, b.x = a.x + pushes[1][0], b.x + pushes[2][0]
    assert b.x - a.x == pytest.approx(0.4)
    _, events = contacts.update([a, b], 0.01)                      # still touching: not a new contact
    assert events == [] and contacts.count == 1
    b.x = a.x + 0.4 + 0.02                                          # clearly apart, then back in
    contacts.update([a, b], 0.02)
    b.x = a.x + 0.395
    _, events = contacts.update([a, b], 0.03)
    assert events == [(0.03, 1, 2)] and contacts.count == 2


def test_wall_contacts(scenario):
    contacts = Contacts(scenario.arena, {1: 0.2})
    s = RobotState(1, 0.0, 0.15, 2.9, 0.0)
    pushes, events = contacts.update([s], 1.0)
    assert sorted(e[2] for e in events) == ["x_min", "y_max"]
    assert pushes[1] == pytest.approx((0.05, -0.1))


def test_lockstep_waits_for_every_present_robot_and_drops_silent_ones():
    lock = Lockstep([1, 2], 0.01, step_timeout_s=2.0)
    lock.report(1, 0.0, wall_s=100.0)
    assert not lock.ready() and lock.waiting_for() == [2]
    assert lock.expire(101.0, since_wall_s=100.0) == []
    assert lock.expire(102.5, since_wall_s=100.0) == [2] and lock.ready()
    lock.advance()
    assert lock.t_s == pytest.approx(0.01) and lock.waiting_for() == [1]
    lock.report(1, 0.01, 103.0)
    lock.report(2, 0.01, 103.0)                                    # robot 2 is back
    assert lock.ready() and 2 not in lock.absent
    assert not lock.report(7, 0.01, 103.0)                         # unknown robot ignored


def test_pacing():
    assert pacing_delay_s(2.0, 1.0, 100.0, 101.0) == pytest.approx(1.0)
    assert pacing_delay_s(2.0, 2.0, 100.0, 101.0) == pytest.approx(0.0)
    assert pacing_delay_s(2.0, 0.5, 100.0, 101.0) == pytest.approx(3.0)
    assert pacing_delay_s(2.0, 0.0, 100.0, 101.0) == 0.0          # as fast as possible


def test_schedule_rates():
    s = Schedule(15.0)
    fired = sum(s.due(k * 0.01) for k in range(1000))              # 10 s of 100 Hz clock
    assert fired in (150, 151)
    s = Schedule(50.0)
    assert s.due(0.0) and not s.due(0.01) and s.due(0.02)
    assert s.due(5.0) and not s.due(5.01)                          # after a gap: no burst


def test_params_reject_bad_values():
    assert sim_params_from_dict({}) == SimParams()
    with pytest.raises(SimParamError, match="hardware.ticks_rate_hz"):      # 50 Hz ticks need a 50 Hz clock
        sim_params_from_dict({"world": {"clock_step_s": 0.05}})
    with pytest.raises(SimParamError, match="world.clock_step_s"):          # shorter than a physics step
        sim_params_from_dict({"world": {"clock_step_s": 0.001}})
    with pytest.raises(SimParamError, match="unknown"):
        sim_params_from_dict({"drive": {"tau": 1.0}})
    with pytest.raises(SimParamError, match=r"'~drive.cmd_timeout' \(did you mean '~drive.cmd_timeout_s'\?\)"):
        sim_params_from_dict({"drive": {"cmd_timeout": 1.0}})
    with pytest.raises(SimParamError, match=r"'~rendr' \(did you mean '~render'\?\)"):
        sim_params_from_dict({"rendr": {}})
    with pytest.raises(SimParamError, match="hardware.servo"):
        sim_params_from_dict({"hardware": {"servo": "magic"}})
    assert sim_params_from_dict({"world": {"robots": [1, 2]}}).world.robots == (1.0, 2.0)


def test_sim_robot_starts_near_but_not_at_the_scenario_pose(hw, scenario):
    p = SimParams()
    spec = scenario.robot(1)
    a = SimRobot(1, hw, scenario, p, render=False)
    b = SimRobot(1, hw, scenario, p, render=False)
    assert a.drive.pose == b.drive.pose                            # seeded
    dx, dy = a.drive.pose[0] - spec.initial_pose[0], a.drive.pose[1] - spec.initial_pose[1]
    assert 0.0 < math.hypot(dx, dy) < 5.0 * p.hardware.placement_std_xy_m
    assert SimRobot(2, hw, scenario, p, render=False).drive.pose[:2] != scenario.robot(2).initial_pose[:2]


def test_sim_robot_never_skips_physics_steps(hw, scenario):
    robot = SimRobot(1, hw, scenario, SimParams(), render=False)
    assert robot.advance_to(1.0) == 200                             # 200 Hz physics
    assert robot.advance_to(1.0) == 0 and robot.advance_to(0.5) == 0
    assert robot.advance_to(1.2) == 40
    assert robot.t_s == pytest.approx(1.2)


def test_sim_robot_outputs_and_external_servo(hw, scenario):
    import dataclasses
    p = SimParams()
    robot = SimRobot(1, hw, scenario, p, render=False)
    counts, first_frame = {TICKS: 0, ANGLE: 0, CAMERA: 0}, None
    for k in range(100):
        for name in robot.due_outputs(k * 0.01):
            counts[name] += 1
            if name == CAMERA and first_frame is None:
                first_frame = k * 0.01
    assert counts == {TICKS: 50, ANGLE: 50, CAMERA: 14}           # 15 Hz, the first frame one period in
    assert first_frame == pytest.approx(0.07)                      # after the world's first state
    ext = SimRobot(1, hw, scenario, dataclasses.replace(p, hardware=dataclasses.replace(p.hardware, servo="external")),
                   render=False)
    assert ANGLE not in ext.due_outputs(0.0)
    ext.set_goal_angle(1.0)
    ext.advance_to(1.0)
    assert ext.servo.theta_rad == 0.0                              # the firmware moves it, not the model
    ext.set_external_angle(0.5)
    assert ext.state(1.0).theta_p == 0.5


def test_sim_robot_others_and_pushes(hw, scenario):
    robot = SimRobot(1, hw, scenario, SimParams(), render=False)
    x0 = robot.drive.pose[0]
    world = [RobotState(1, 1.0, 0.0, 0.0, 0.0, push_x=0.01), RobotState(2, 1.0, 2.0, 1.0, 0.0, v=0.1)]
    robot.update_others(world)
    robot.update_others(world)                                      # the same world state twice: one push
    assert robot.drive.pose[0] == pytest.approx(x0 + 0.01)
    (rid, pose, theta_p), = robot.others_at(1.5)
    assert rid == 2 and pose[0] == pytest.approx(2.05)


def test_sim_robot_renders_the_others(hw, scenario):
    robot = SimRobot(1, hw, scenario, SimParams())
    x, y, theta = robot.drive.pose
    ahead = (x + 1.0 * math.cos(theta), y + 1.0 * math.sin(theta), theta)
    robot.update_others([RobotState(2, 0.0, *ahead)])
    import sys
    import os
    sys.path.insert(0, os.path.dirname(__file__))
    from sim_vision_helpers import detected_ids
    ids = detected_ids(robot.render(0.0))
    assert 11 in ids                                                # robot 2's face 1 looks back at us
    assert np.all(robot.render(0.0, noisy=False) == robot.render(0.0, noisy=False))


def test_sim_yaml_holds_exactly_the_defaults():
    """config/sim.yaml and the dataclass defaults are the same numbers (no silent drift)."""
    import os
    import yaml
    path = os.path.join(os.path.dirname(__file__), "..", "..", "config", "sim.yaml")
    with open(path) as f:
        assert sim_params_from_dict(yaml.safe_load(f)) == SimParams()


def test_robots_driving_into_each_other_touch_once_and_never_overlap(hw, scenario):
    """Lock-step in one process: two hardware cores, the world's contacts and pushes."""
    p = SimParams()
    robots = {rid: SimRobot(rid, hw, scenario, p, render=False) for rid in (1, 2)}
    robots[1].drive.pose, robots[2].drive.pose = (1.0, 1.5, 0.0), (2.0, 1.5, math.pi)
    contacts = Contacts(scenario.arena, {1: hw.body_radius_m, 2: hw.body_radius_m})
    closest = math.inf
    for k in range(1, 801):                                     # 8 s at 100 Hz
        t = k * 0.01
        states = []
        for robot in robots.values():
            robot.set_cmd(0.15, 0.0)                            # head-on, both keep pushing
            robot.advance_to(t)
            states.append(robot.state(t))
        pushes, _ = contacts.update(states, t)
        for s in states:
            s.push_x, s.push_y = pushes[s.robot_id]
        for robot in robots.values():
            robot.update_others(states)
        a, b = robots[1].drive.pose, robots[2].drive.pose
        closest = min(closest, math.hypot(b[0] - a[0], b[1] - a[1]))
    assert contacts.count == 1
    assert closest > 2.0 * hw.body_radius_m - 0.005              # one step of travel at most
    assert robots[1].drive.pose[0] < 1.5 < robots[2].drive.pose[0]
