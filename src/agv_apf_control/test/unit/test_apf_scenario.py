"""The paper experiment (paper_experiment.yaml) in closed loop: robots 1 and 2 with the unicycle,
this controller and the APF, static robots 3 and 4 and each other as obstacles."""
import dataclasses

import numpy as np
import pytest

from agv_apf_control.simulation import simulate


def test_paper_scenario_safe_and_accurate(paper_scenario, params):
    result = simulate(paper_scenario, params)
    assert result.t_s[-1] == pytest.approx(paper_scenario.duration_s)
    # measured 0.546 m with the default vortex_yield (its pair roundabout turns robots 1 and 2 about
    # each other nearer than the pure field pushes them: 0.570 m with avoidance paper); r = 0.45 m
    assert result.min_distance_m() > params.r_m + 0.07
    paper = simulate(paper_scenario, dataclasses.replace(params, avoidance="paper", approach_rate_per_s=0.0))
    assert paper.min_distance_m() > params.r_m + 0.1
    for robot_id in (1, 2):
        position, heading = result.final_error(robot_id)
        assert position < 0.005 and heading < 0.01                   # measured 0.0002 m, 0.0001 rad
        end = result.virtual[robot_id][-1]
        assert end == pytest.approx(paper_scenario.robot(robot_id).trajectory[-1].end, abs=1e-9)
        v = result.commands[robot_id][:, 0]
        assert np.abs(v).max() <= params.max_v_m_s + 1e-12


@pytest.mark.parametrize("seed", [0, 1])
def test_paper_scenario_with_estimate_noise_delay_and_blind_camera(paper_scenario, params, seed):
    """4 cm / 0.04 rad pose noise, 0.2 s command delay, 3 cm placement error, other robots frozen
    5 s of every 10 s (camera on the landmarks; the frozen robot grows as a stale obstacle): still no
    two centres closer than r + 5 cm."""
    rng = np.random.default_rng(100 + seed)
    offsets = {i: (rng.normal(0, 0.03), rng.normal(0, 0.03), rng.normal(0, 0.05)) for i in (1, 2)}
    result = simulate(paper_scenario, params, seed=seed, noise_xy_m=0.04, noise_theta_rad=0.04, delay_steps=4,
                      initial_offsets=offsets, blind_s=5.0, seen_s=5.0)
    assert result.min_distance_m() > params.r_m + 0.05                # measured 0.521, 0.514 m (no growth 0.552, 0.532)
    for robot_id in (1, 2):
        assert result.final_error(robot_id)[0] < 0.05                 # measured <= 0.010 m


def test_paper_scenario_with_slow_drive_and_late_commands(paper_scenario, params):
    """0.3 s first-order drive lag plus 0.3 s command delay, 3 cm noise, blind camera: the latency
    that made the stiffer, harder-saturating tuning (k2 100, cap 50) chatter into r (0.24 m). The stale
    growth costs margin here (README "Stale obstacles"): both robots, blind at once, back off from
    each other's grown obstacle, and when the fresh reports shrink it they drive back in with 0.6 s
    of lag: 0.482 m (0.536 m without growth)."""
    result = simulate(paper_scenario, params, seed=3, noise_xy_m=0.03, noise_theta_rad=0.03, delay_steps=6,
                      lag_s=0.3, blind_s=5.0, seen_s=5.0)
    assert result.min_distance_m() > params.r_m + 0.02                # measured 0.482 m
    for robot_id in (1, 2):
        assert result.final_error(robot_id)[0] < 0.05


def test_paper_scenario_needs_the_moving_robots_to_see_each_other(paper_scenario, params):
    """Without robots 1 and 2 as each other's obstacles both swerve around their static robot into
    the middle and meet there at 0.29 m: the reason the camera must look at the robot that matters
    (agv_bt's risk policy; the paper's closest rule tracks static robot 4 for robot 1 until ~29 s).
    Paper field (the rotational terms happen to pass the static robots on the outer side here: not a
    guarantee)."""
    result = simulate(paper_scenario, dataclasses.replace(params, avoidance="paper"), mutual=False)
    assert result.min_distance_m() < params.r_m - 0.1


LATENCY = dict(noise_xy_m=0.03, noise_theta_rad=0.03, delay_steps=6, lag_s=0.3)


def link_cut(scenario, since_start_s, duration_s):
    """Robots 1 and 2 get no report of each other's position for ``duration_s`` from ``since_start_s``
    after the start (issue 10: robot 1's WiFi cut, rejoin 1-1.8 s after the link is back)."""
    a = scenario.start_time_s + since_start_s
    return ((a, a + duration_s, 1, 2), (a, a + duration_s, 2, 1))


def pair_distance_m(result, a=1, b=2):
    return float(np.hypot(*(result.poses[a][:, :2] - result.poses[b][:, :2]).T).min())


@pytest.mark.parametrize("since_start_s, duration_s", [(19.0, 6.7), (20.0, 5.0), (21.0, 6.7), (22.5, 5.85)])
def test_link_cut_mid_encounter_keeps_r_with_grown_stale_obstacles(paper_scenario, params, since_start_s, duration_s):
    """Robots 1 and 2 lose each other's reports for 5-6.7 s while they meet, with 0.3 s drive lag and
    command delay: the stale obstacle grows by max_v x (age - grace), so they stay apart."""
    result = simulate(paper_scenario, params, seed=3, withheld=link_cut(paper_scenario, since_start_s, duration_s),
                      **LATENCY)
    assert pair_distance_m(result) > params.r_m + 0.05                # measured 0.507-0.537 m over 15 cuts
    assert result.min_distance_m() > params.r_m + 0.03                # any pair; measured >= 0.492 m


def test_link_cut_without_growth_brings_the_robots_into_r(paper_scenario, params):
    """The cause (issue 10): with every report used as if current (stale_growth_m_s 0) robot 2 avoids
    where robot 1 was at the cut, then forgets it after obstacle_memory_s. Paper field (with the
    rotational terms this cut happens to keep 0.82 m: not a guarantee)."""
    plain = dataclasses.replace(params, stale_growth_m_s=0.0, avoidance="paper")
    result = simulate(paper_scenario, plain, seed=3, withheld=link_cut(paper_scenario, 21.0, 6.7), **LATENCY)
    assert pair_distance_m(result) < params.r_m - 0.15                # measured 0.254 m
