"""Validation of a scenario before anything starts (``run_experiment --check``; the runner runs it first).

``check_scenario(d, hardware, limits)`` returns a list of ``Problem(key, text)``, one per problem,
each naming the scenario key at fault (e.g. ``robots[2].initial_pose``). Rules:

- schema: what ``agv_common.config.scenario_from_dict`` rejects (missing/wrong keys, duplicate
  ids, a moving robot without a trajectory), and unknown keys at the top level and per robot;
- team size: 1 to ``limits.max_robots`` robots;
- capacity: every device marker id of a robot (``marker_id_range``, SPEC Sec. 2) inside the ArUco
  dictionary (``landmarks.dictionary``); landmark marker ids inside it too, and distinct;
- marker-id clash: a landmark marker id owned by a robot's device;
- start overlap: two robots' start positions closer than two body radii plus ``start_margin_m``;
- end overlap (with ``bounds``, the acceptance bounds of config/evaluation.yaml's done_criteria,
  the scenario's own overrides applied): two robots' end positions (a moving robot's last leader
  pose, a static robot's pose) closer than ``min_distance_m`` + 2 ``track_final_m``, so that no run
  can pass both checks (one robot on its goal keeps the other off its own);
- arena: a start pose, or any point of a leader path (the virtual robot of agv_apf_control,
  sampled every ``path_step_s``), closer than one body radius to the arena's edge or outside it;
- landmarks: the centre on one of the arena's four edges (within ``wall_tolerance_m``) and its
  face normal within ``normal_tolerance_deg`` of that edge's inward normal.

No ROS: the runner and the tests call it on dicts parsed from YAML.
"""
import math
from dataclasses import dataclass

from agv_apf_control.virtual_robot import VirtualRobot
from agv_common import config, textures
from agv_common.angles import wrap_angle
from agv_common.device import marker_id_range

TOP_KEYS = {"scenario", "duration_s", "start_time_s", "arena", "landmarks", "robots", "static_obstacles",
            "done_criteria",       # a scenario's own acceptance bounds (config/evaluation.yaml), each with its reason
            "imperfections"}       # the simulated lab's errors (agv_sim.imperfections)
ROBOT_KEYS = {"id", "moving", "initial_pose", "trajectory"}


@dataclass(frozen=True)
class Problem:
    key: str        # the scenario key at fault, e.g. robots[1].initial_pose
    text: str

    def line(self):
        return "%s: %s" % (self.key, self.text)


@dataclass(frozen=True)
class CheckLimits:
    """config/evaluation.yaml's ``scenario_check`` section (meanings and units there)."""
    max_robots: int
    start_margin_m: float
    wall_tolerance_m: float
    normal_tolerance_deg: float
    path_step_s: float

    @staticmethod
    def from_dict(d):
        w = "evaluation.scenario_check"
        return CheckLimits(int(config._positive(d, "max_robots", w)), config._positive(d, "start_margin_m", w),
                           config._positive(d, "wall_tolerance_m", w), config._positive(d, "normal_tolerance_deg", w),
                           config._positive(d, "path_step_s", w))


def check_scenario(d, hardware, limits, bound_keys=(), bounds=None):
    """Every problem of scenario dict ``d`` (an empty list: the scenario can run). bound_keys: the
    acceptance bounds a scenario's ``done_criteria`` may override (config/evaluation.yaml's); bounds:
    their values (name -> number) for the end-overlap rule, or None to skip it."""
    if not isinstance(d, dict):
        return [Problem("scenario", "the file is not a YAML mapping")]
    problems = _unknown_keys(d) + _overrides(d.get("done_criteria"), bound_keys)
    try:
        scenario = config.scenario_from_dict(d)
    except config.ConfigError as err:
        return problems + [Problem(_key_of(str(err)), str(err))]
    radius = hardware.body_radius_m
    problems += _team_size(scenario, limits)
    problems += _marker_ids(scenario, hardware)
    problems += _start_overlaps(scenario, 2.0 * radius + limits.start_margin_m)
    if bounds is not None and not any(p.key.startswith("done_criteria") for p in problems):
        effective = dict(bounds, **(d.get("done_criteria") or {}))
        problems += _end_overlaps(scenario, effective["min_distance_m"] + 2.0 * effective["track_final_m"])
    problems += _inside_arena(scenario, radius, limits.path_step_s)
    problems += _landmarks_on_walls(scenario, limits)
    if scenario.start_time_s < 0.0 or scenario.start_time_s >= scenario.duration_s:
        problems.append(Problem("start_time_s", "must be in [0, duration_s = %g) s, got %g"
                                % (scenario.duration_s, scenario.start_time_s)))
    return problems


def _key_of(message):
    """The key a ConfigError names ('missing parameter 'robots[1].id'' -> robots[1].id)."""
    parts = message.split("'")
    return parts[1] if len(parts) >= 3 else "scenario"


def _overrides(overrides, bound_keys):
    if overrides is None:
        return []
    if not isinstance(overrides, dict):
        return [Problem("done_criteria", "must map acceptance bounds to values")]
    problems = []
    for k, v in overrides.items():
        if k not in bound_keys:
            problems.append(Problem("done_criteria.%s" % k, "not an acceptance bound of config/evaluation.yaml "
                                    "(%s)" % ", ".join(sorted(bound_keys))))
        elif not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            problems.append(Problem("done_criteria.%s" % k, "must be a number, got %r" % (v,)))
    return problems


def _unknown_keys(d):
    problems = [Problem(k, "unknown key (expected one of %s)" % ", ".join(sorted(TOP_KEYS)))
                for k in sorted(set(d) - TOP_KEYS, key=str)]
    for i, r in enumerate(d.get("robots") or []):
        if isinstance(r, dict):
            problems += [Problem("robots[%d].%s" % (i, k), "unknown key (expected one of %s)"
                                 % ", ".join(sorted(ROBOT_KEYS))) for k in sorted(set(r) - ROBOT_KEYS, key=str)]
    return problems


def _team_size(scenario, limits):
    n = len(scenario.robots)
    if 1 <= n <= limits.max_robots:
        return []
    return [Problem("robots", "needs 1 to %d robots, got %d" % (limits.max_robots, n))]


def dictionary_size(name):
    """Number of markers of the OpenCV ArUco dictionary ``name``; ValueError when unknown."""
    return int(textures.dictionary(name).bytesList.shape[0])


def _marker_ids(scenario, hardware):
    lms = scenario.landmarks
    try:
        size = dictionary_size(lms.dictionary)
    except ValueError as err:
        return [Problem("landmarks.dictionary", str(err))]
    problems = []
    owner = {}
    for i, spec in enumerate(scenario.robots):
        ids = marker_id_range(spec.id, hardware.ids_per_robot)
        if spec.id < 1 or ids[-1] >= size:
            problems.append(Problem("robots[%d].id" % i, "robot id %d is beyond the marker-id capacity: its device "
                                    "ids %d..%d must lie in %s's 0..%d (ids 1..%d)" % (
                                        spec.id, ids[0], ids[-1], lms.dictionary, size - 1,
                                        (size - 1) // hardware.ids_per_robot)))
        owner.update({m: spec.id for m in ids})
    seen = {}
    for i, lm in enumerate(lms.items):
        key = "landmarks.items[%d].marker_ids" % i
        for m in lm.marker_ids:
            if not 0 <= m < size:
                problems.append(Problem(key, "marker id %d is outside %s (0..%d)" % (m, lms.dictionary, size - 1)))
            elif m in owner:
                problems.append(Problem(key, "marker id %d of landmark %d is a device marker of robot %d "
                                        "(ids %d..%d)" % (m, lm.id, owner[m], marker_id_range(owner[m], hardware.
                                                          ids_per_robot)[0], marker_id_range(
                                            owner[m], hardware.ids_per_robot)[-1])))
            elif m in seen:
                problems.append(Problem(key, "marker id %d is also on landmark %d" % (m, seen[m])))
            seen.setdefault(m, lm.id)
    return problems


def _start_overlaps(scenario, min_gap_m):
    problems = []
    robots = scenario.robots
    for j in range(len(robots)):
        for i in range(j):
            a, b = robots[i].initial_pose, robots[j].initial_pose
            d = math.hypot(a[0] - b[0], a[1] - b[1])
            if d < min_gap_m:
                problems.append(Problem("robots[%d].initial_pose" % j, "robot %d starts %.3f m from robot %d, closer "
                                        "than two body radii plus the margin (%.3f m)" % (
                                            robots[j].id, d, robots[i].id, min_gap_m)))
    return problems


def _end_position(robot):
    """Where ``robot`` ends: its leader's last pose (moving) or where it stands (x, y), m."""
    if robot.moving:
        x, y, _ = VirtualRobot(robot.trajectory).end_pose
        return x, y
    return robot.initial_pose[0], robot.initial_pose[1]


def _end_overlaps(scenario, min_gap_m):
    problems = []
    robots = scenario.robots
    ends = [_end_position(r) for r in robots]
    for j in range(len(robots)):
        for i in range(j):
            d = math.hypot(ends[i][0] - ends[j][0], ends[i][1] - ends[j][1])
            if d < min_gap_m and (robots[i].moving or robots[j].moving):
                key = "robots[%d].trajectory" % (j if robots[j].moving else i)
                problems.append(Problem(key, "robots %d and %d end %.3f m apart, closer than min_distance_m + 2 "
                                        "track_final_m (%.3f m): one of them cannot reach its goal and keep the "
                                        "distance" % (robots[i].id, robots[j].id, d, min_gap_m)))
    return problems


def _outside(arena, x, y, radius_m):
    return not (arena.x_min + radius_m <= x <= arena.x_max - radius_m
                and arena.y_min + radius_m <= y <= arena.y_max - radius_m)


def _inside_arena(scenario, radius_m, step_s):
    a = scenario.arena
    problems = []
    if a.x_max - a.x_min <= 2.0 * radius_m or a.y_max - a.y_min <= 2.0 * radius_m:
        return [Problem("arena", "x and y extents must exceed two body radii (%.2f m)" % (2.0 * radius_m))]
    bounds = "[%g, %g] x [%g, %g] less one body radius (%.2f m)" % (a.x_min, a.x_max, a.y_min, a.y_max, radius_m)
    for i, spec in enumerate(scenario.robots):
        x, y, _ = spec.initial_pose
        if _outside(a, x, y, radius_m):
            problems.append(Problem("robots[%d].initial_pose" % i, "start (%.2f, %.2f) is outside the arena %s"
                                    % (x, y, bounds)))
        for j, segment in enumerate(spec.trajectory):
            where = _first_point_outside(segment, a, radius_m, step_s)
            if where is not None:
                problems.append(Problem("robots[%d].trajectory[%d]" % (i, j), "the leader path leaves the arena %s "
                                        "at (%.2f, %.2f)" % (bounds, where[0], where[1])))
    return problems


def _first_point_outside(segment, arena, radius_m, step_s):
    """The first sampled point of one segment's virtual-robot path outside the arena, or None."""
    try:
        leader = VirtualRobot([segment])
    except ValueError:
        return None                        # a degenerate line: the schema and the controller reject it
    n = max(1, int(math.ceil(leader.duration_s / step_s)))
    for k in range(n + 1):
        ref = leader.reference(min(k * step_s, leader.duration_s))
        if _outside(arena, ref.x_m, ref.y_m, radius_m):
            return ref.x_m, ref.y_m
    return None


def _walls(arena):
    """(name, inward-normal heading rad, distance of (x, y) to the wall line) of the four edges."""
    return (("y_max", -math.pi / 2.0, lambda x, y: abs(y - arena.y_max)),
            ("y_min", math.pi / 2.0, lambda x, y: abs(y - arena.y_min)),
            ("x_max", math.pi, lambda x, y: abs(x - arena.x_max)),
            ("x_min", 0.0, lambda x, y: abs(x - arena.x_min)))


def landmark_wall(arena, x, y, tolerance_m):
    """(wall name, inward normal heading) of the edge landmark (x, y) stands on, or None."""
    a = arena
    if not (a.x_min - tolerance_m <= x <= a.x_max + tolerance_m and a.y_min - tolerance_m <= y <= a.y_max
            + tolerance_m):
        return None
    for name, inward, distance in _walls(arena):
        if distance(x, y) <= tolerance_m:
            return name, inward
    return None


def _landmarks_on_walls(scenario, limits):
    problems = []
    for i, lm in enumerate(scenario.landmarks.items):
        wall = landmark_wall(scenario.arena, lm.x, lm.y, limits.wall_tolerance_m)
        if wall is None:
            problems.append(Problem("landmarks.items[%d]" % i, "landmark %d at (%.2f, %.2f) is not on the arena's "
                                    "boundary (within %.3f m)" % (lm.id, lm.x, lm.y, limits.wall_tolerance_m)))
            continue
        off_deg = math.degrees(abs(wrap_angle(lm.normal_yaw - wall[1])))
        if off_deg > limits.normal_tolerance_deg:
            problems.append(Problem("landmarks.items[%d].normal_yaw" % i, "landmark %d on wall %s faces %.1f deg "
                                    "away from the arena's inside (normal_yaw %.4f, inward %.4f; tolerance %g deg)" % (
                                        lm.id, wall[0], off_deg, lm.normal_yaw, wall[1], limits.normal_tolerance_deg)))
    return problems


def plan_lines(scenario, path):
    """The one-screen plan of ``run_experiment --check``: robots, roles, landmarks, duration."""
    a = scenario.arena
    lines = ["scenario %s (%s)" % (scenario.name, path),
             "  arena [%g, %g] x [%g, %g] m (%.1f x %.1f m); duration %g s, start signal at %g s" % (
                 a.x_min, a.x_max, a.y_min, a.y_max, a.x_max - a.x_min, a.y_max - a.y_min, scenario.duration_s,
                 scenario.start_time_s),
             "  robots (%d: %d moving, %d static):" % (len(scenario.robots), sum(r.moving for r in scenario.robots),
                                                       sum(not r.moving for r in scenario.robots))]
    for spec in scenario.robots:
        x, y, th = spec.initial_pose
        role = "static"
        if spec.moving:
            leader = VirtualRobot(spec.trajectory)
            ex, ey, _ = leader.end_pose
            role = "moving, %d segment(s), leader %.1f s to (%.2f, %.2f)" % (
                len(spec.trajectory), leader.duration_s, ex, ey)
        lines.append("    %-8s start (%.2f, %.2f, %5.1f deg)  %s" % (spec.name, x, y, math.degrees(th), role))
    lines.append("  landmarks (%d, %s):" % (len(scenario.landmarks.items), scenario.landmarks.dictionary))
    for lm in scenario.landmarks.items:
        wall = landmark_wall(scenario.arena, lm.x, lm.y, 1e-3)
        lines.append("    %-3d at (%.2f, %.2f) on %s, markers %s" % (lm.id, lm.x, lm.y, wall[0] if wall else "?",
                                                                    ",".join(str(m) for m in lm.marker_ids)))
    if scenario.static_obstacles:
        lines.append("  static obstacles: %d" % len(scenario.static_obstacles))
    return lines
