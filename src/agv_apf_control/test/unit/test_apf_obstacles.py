"""Other robots as obstacles: vision memory, network source, rejections."""
import math

import pytest

from agv_apf_control.obstacles import ObstacleTracker, StaleGrowth, robot_obstacles, static_obstacles
from agv_apf_control.potential import gradient
from agv_common.config import StaticObstacle


def tracker(source="paper", memory_s=6.0):
    return ObstacleTracker(own_id=1, known_ids=[1, 2, 3, 4], source=source, memory_s=memory_s)


def test_vision_memory_keeps_then_forgets():
    t = tracker()
    assert t.update("vision", 4, 1.3, 1.0, 10.0) is None
    assert t.positions(15.9) == {4: (1.3, 1.0)}
    assert t.positions(16.1) == {}
    assert t.update("vision", 4, 1.31, 1.01, 16.0) is None                  # seen again: refreshed
    assert t.positions(16.1) == {4: (1.31, 1.01)}


def test_rejections_name_the_reason():
    t = tracker()
    assert "own id" in t.update("vision", 1, 0.0, 0.0, 1.0)
    assert "unknown" in t.update("vision", 7, 0.0, 0.0, 1.0)
    assert "non-finite" in t.update("vision", 2, math.nan, 0.0, 1.0)
    assert "non-finite" in t.update("network", 2, 0.0, math.inf, 1.0)
    assert t.positions(1.0) == {}


def test_sources_are_selected():
    for source, expected in (("paper", {2: (1.0, 1.0)}), ("network", {2: (1.1, 1.0), 3: (2.7, 2.1)}),
                             ("both", {2: (1.1, 1.0), 3: (2.7, 2.1)})):
        t = tracker(source)
        t.update("vision", 2, 1.0, 1.0, 5.0)
        t.update("network", 2, 1.1, 1.0, 5.5)
        t.update("network", 3, 2.7, 2.1, 5.5)
        assert t.positions(6.0) == expected
    t = tracker("both")
    t.update("network", 2, 1.1, 1.0, 5.0)
    t.update("vision", 2, 1.0, 1.0, 5.5)                                      # vision newer wins
    assert t.positions(6.0) == {2: (1.0, 1.0)}


def test_obstacle_lists():
    obstacles = robot_obstacles({4: (1.3, 1.0), 2: (3.0, 1.9)}, 0.45, 1.0)
    assert [(o.key, o.x_m, o.r_m, o.R_m) for o in obstacles] == [(2, 3.0, 0.45, 1.0), (4, 1.3, 0.45, 1.0)]
    fixed = static_obstacles([StaticObstacle(1.0, 2.0, 0.3, 0.8), StaticObstacle(0.0, 0.0, 0.25, 0.6)])
    assert [(o.key, o.y_m, o.r_m, o.R_m) for o in fixed] == [(-1, 2.0, 0.3, 0.8), (-2, 0.0, 0.25, 0.6)]


def test_unknown_source_is_refused():
    with pytest.raises(ValueError):
        tracker("radio")


def test_reports_carry_the_age_of_the_newest_report():
    t = tracker("both")
    t.update("network", 2, 1.1, 1.0, 5.0)
    t.update("vision", 2, 1.0, 1.0, 5.5)
    t.update("network", 3, 2.7, 2.1, 4.0)
    assert t.reports(6.25) == {2: (1.0, 1.0, 0.75), 3: (2.7, 2.1, 2.25)}
    assert t.reports(5.0)[3][2] == 1.0
    assert t.reports(3.0)[3][2] == 0.0                                        # stamped ahead of the clock: age 0


def test_stale_obstacle_grows_by_rate_times_age_beyond_grace():
    growth = StaleGrowth(rate_m_s=0.25, grace_s=0.5, max_m=1.0)
    reports = {2: (1.0, 2.0, 0.3), 3: (3.0, 1.0, 2.5), 4: (0.0, 0.0, 20.0), 5: (1.5, 1.5, 2.5)}
    obstacles = {o.key: o for o in robot_obstacles(reports, 0.45, 1.0, growth, static_ids=[5])}
    assert (obstacles[2].r_m, obstacles[2].R_m) == (0.45, 1.0)               # fresh (age < grace): unchanged
    assert obstacles[3].r_m == pytest.approx(0.45 + 0.25 * 2.0)              # r + g (a - grace) = 0.95 m
    assert obstacles[3].R_m == pytest.approx(1.0 + 0.25 * 2.0)               # R + g (a - grace) = 1.50 m
    assert (obstacles[3].x_m, obstacles[3].y_m) == (3.0, 1.0)
    assert (obstacles[4].r_m, obstacles[4].R_m) == pytest.approx((1.45, 2.0))  # capped at max_m = 1 m
    assert (obstacles[5].r_m, obstacles[5].R_m) == (0.45, 1.0)               # a static robot cannot have moved
    assert growth.margin_m(0.5) == 0.0 and growth.margin_m(0.9) == pytest.approx(0.1)


def test_no_age_or_no_growth_keeps_the_paper_obstacle():
    plain = robot_obstacles({3: (3.0, 1.0)}, 0.45, 1.0, StaleGrowth(0.25, 0.5, 1.0))
    assert (plain[0].r_m, plain[0].R_m) == (0.45, 1.0)
    assert (robot_obstacles({3: (3.0, 1.0, 4.0)}, 0.45, 1.0)[0].r_m) == 0.45   # default NO_GROWTH


def test_grown_obstacle_pushes_as_the_worst_case_position():
    """The gradient of a stale obstacle with margin m at distance l equals that of a current one
    at l - m: the potential of the closest place the other robot can have reached."""
    stale = robot_obstacles({2: (0.0, 0.0, 2.5)}, 0.45, 1.0, StaleGrowth(0.25, 0.5, 1.0))[0]
    current = robot_obstacles({2: (0.0, 0.0)}, 0.45, 1.0)[0]
    g_stale = gradient((1.2, 0.0), stale, max_slope_per_m=1.0, gain=0.02)
    g_current = gradient((0.7, 0.0), current, max_slope_per_m=1.0, gain=0.02)
    assert g_stale[0] == pytest.approx(g_current[0], rel=1e-12) and g_stale[0] < 0.0     # points at the obstacle
    assert gradient((1.2, 0.0), current, max_slope_per_m=1.0, gain=0.02) == (0.0, 0.0)   # fresh: outside R
