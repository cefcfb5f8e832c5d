"""Other robots as obstacles: vision memory, network source, rejections."""
import math

import pytest

from agv_apf_control.obstacles import ObstacleTracker, robot_obstacles, static_obstacles
from agv_common.config import StaticObstacle


def tracker(source="vision", memory_s=6.0):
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
    for source, expected in (("vision", {2: (1.0, 1.0)}), ("network", {2: (1.1, 1.0), 3: (2.7, 2.1)}),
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
