"""The paper experiment (paper_experiment.yaml) in closed loop: robots 1 and 2 with the unicycle,
this controller and the APF, static robots 3 and 4 and each other as obstacles."""
import numpy as np
import pytest

from agv_apf_control.simulation import simulate


def test_paper_scenario_safe_and_accurate(paper_scenario, params):
    result = simulate(paper_scenario, params)
    assert result.t_s[-1] == pytest.approx(paper_scenario.duration_s)
    # measured 0.570 m; r = 0.45 m
    assert result.min_distance_m() > params.r_m + 0.1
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
    5 s of every 10 s (camera on the landmarks): still no two centres closer than r + 5 cm."""
    rng = np.random.default_rng(100 + seed)
    offsets = {i: (rng.normal(0, 0.03), rng.normal(0, 0.03), rng.normal(0, 0.05)) for i in (1, 2)}
    result = simulate(paper_scenario, params, seed=seed, noise_xy_m=0.04, noise_theta_rad=0.04, delay_steps=4,
                      initial_offsets=offsets, blind_s=5.0, seen_s=5.0)
    assert result.min_distance_m() > params.r_m + 0.05                # measured 0.552, 0.532 m
    for robot_id in (1, 2):
        assert result.final_error(robot_id)[0] < 0.05                 # measured <= 0.010 m


def test_paper_scenario_with_slow_drive_and_late_commands(paper_scenario, params):
    """0.3 s first-order drive lag plus 0.3 s command delay, 3 cm noise, blind camera: the latency
    that made the stiffer, harder-saturating tuning (k2 100, cap 50) chatter into r (0.24 m)."""
    result = simulate(paper_scenario, params, seed=3, noise_xy_m=0.03, noise_theta_rad=0.03, delay_steps=6,
                      lag_s=0.3, blind_s=5.0, seen_s=5.0)
    assert result.min_distance_m() > params.r_m + 0.05                # measured 0.536 m
    for robot_id in (1, 2):
        assert result.final_error(robot_id)[0] < 0.05


def test_paper_scenario_needs_the_moving_robots_to_see_each_other(paper_scenario, params):
    """Without robots 1 and 2 as each other's obstacles both swerve around their static robot into
    the middle and meet there at 0.29 m: the reason obstacle_source defaults to 'both' (the camera
    tracks the closest robot, which for robot 1 is static robot 4 until ~29 s)."""
    result = simulate(paper_scenario, params, mutual=False)
    assert result.min_distance_m() < params.r_m - 0.1
