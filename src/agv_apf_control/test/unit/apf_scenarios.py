"""Small scenarios built in code for the closed-loop tests (a unique module name: every package's
test/unit runs in one pytest session)."""
from agv_common import config


def pose(x, y, theta):
    return {"x": x, "y": y, "theta": theta}


def one_robot_scenario(initial_pose, trajectory, duration_s, static_obstacles=(), others=()):
    """A scenario dict with robot 1 moving, ``others`` (id, pose) standing still."""
    robots = [{"id": 1, "moving": True, "initial_pose": pose(*initial_pose), "trajectory": list(trajectory)}]
    robots += [{"id": i, "moving": False, "initial_pose": pose(*p)} for i, p in others]
    return config.scenario_from_dict({
        "scenario": "unit", "duration_s": duration_s, "start_time_s": 0.0,
        "arena": {"x_min": -5.0, "x_max": 5.0, "y_min": -5.0, "y_max": 5.0, "wall_y": 5.0},
        "landmarks": {"dictionary": "DICT_5X5_1000", "square_length_m": 0.12, "marker_length_m": 0.08, "items": []},
        "robots": robots,
        "static_obstacles": [{"x": o[0], "y": o[1], "r": o[2], "R": o[3]} for o in static_obstacles]})
