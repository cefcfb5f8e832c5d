"""The search for robots not seen yet (agv_bt.search, agv_bt.risk.unseen_sector_scores; issue 22).

Coverage memory and sector scores one by one, then the whole tree in a small world: this robot
drives its plan, a static robot stands near its path, a third robot the camera has never seen
approaches from the side. The camera is simulated (15 Hz, the camera's horizontal view, devices
detected up to the search's detection range, servo at its speed limit); the tree gets the true
pose (this is about where the camera looks, not localization).
"""
import math

import py_trees
import pytest

from agv_apf_control.virtual_robot import VirtualRobot
from agv_bt import behaviours as b
from agv_bt.aiming import camera_bearing, point_in_base
from agv_bt.inputs import DeviceSighting
from agv_bt.params import BtParams, SearchParams
from agv_bt.pid import servo_limits_rad
from agv_bt.risk import OwnMotion, unseen_sector_scores
from agv_bt.search import Coverage, half_fov_rad, ray_to_box_m
from agv_bt.tree import PerceptionTree
from agv_common.config import ConfigError, Segment, default_paths, load_robot, load_scenario

HW = load_robot(default_paths()["robot"])
SCENARIO = load_scenario(default_paths()["scenario"])
LIMITS = servo_limits_rad(HW.servo, BtParams().servo_margin_rad)
SMALL = ((0.01 ** 2, 0.0), (0.0, 0.01 ** 2))
R_M = 1.0                   # the control's R: each robot must know the other before they are this close


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def coverage(free_box=None):
    return Coverage(BtParams().search.coverage(HW), free_box)


def test_camera_view_and_sector_width():
    assert half_fov_rad(HW.camera) == pytest.approx(math.atan(320.0 / 615.0))      # 27.5 deg
    with pytest.raises(ValueError, match="sectors"):
        Coverage(SearchParams(sectors=6).coverage(HW))                                # 60 deg > the view


def test_a_sector_is_swept_only_after_the_dwell_not_by_a_slew():
    cov = coverage()
    pose = (1.0, 1.0, 0.0)                                    # sector 0: bearings -15..15 deg
    cov.observe(0.0, pose, 0.0)
    cov.observe(0.1, pose, 0.0)
    assert cov.swept_s[0] is None                             # 0.1 s < dwell 0.2 s
    cov.observe(0.2, pose, 0.0)
    assert cov.swept_s[0] == pytest.approx(0.2)
    assert cov.swept_s[1] is None and cov.swept_s[11] is None  # 15..45 deg is not wholly in view
    cov = coverage()
    for k in range(10):                                       # a 3 rad/s slew past sector 1 (30 deg)
        cov.observe(0.1 * k, pose, -0.5 + 0.3 * k)
    assert cov.swept_s[1] is None


def test_the_clear_distance_shrinks_with_age_and_a_wall_empties_a_sector():
    cov = coverage()
    assert cov.clear_m(0, 5.0) == pytest.approx(2.0 * HW.body_radius_m)     # never swept: could be here
    for t in (0.0, 0.1, 0.2):
        cov.observe(t, (1.0, 1.0, 0.0), 0.0)
    assert cov.clear_m(0, 0.2) == pytest.approx(2.5)
    assert cov.clear_m(0, 10.2) == pytest.approx(2.5 - 0.1 * 10.0)
    box = (0.2, 3.8, 0.2, 2.8)                                # paper arena less one body radius
    assert ray_to_box_m(2.0, 2.5, math.pi / 2, box) == pytest.approx(0.3)
    cov = coverage(box)
    up = 3                                                    # sector 3: bearing +90 deg, towards the wall
    assert cov.empty(up, (2.0, 2.5, 0.0), 0.0)                # 0.3-0.35 m to the wall: no robot fits (0.4 m)
    assert not cov.empty(up, (2.0, 2.0, 0.0), 0.0)            # never swept, 0.8 m: one could be there
    cov.swept_s[up] = 0.0                                     # swept: clear 2.5 m
    assert cov.empty(up, (2.0, 2.0, 0.0), 1.0)
    assert not cov.empty(up, (2.0, 0.3, 0.0), 1.0)            # 2.5 m to the wall: room beyond the clear 2.4 m


def test_sectors_behind_the_servo_range_are_not_candidates():
    cov = coverage()
    pose = (2.0, 1.5, 0.0)
    candidates = cov.candidates(pose, 0.0, LIMITS)
    assert 6 not in candidates                                # straight behind (180 deg): out of reach
    assert {0, 1, 2, 3, 4, 8, 9, 10, 11} <= set(candidates)


def test_sectors_the_robot_drives_into_score_higher_and_a_sweep_lowers_the_score():
    params = BtParams()
    cov = coverage()
    pose = (2.0, 1.5, 0.0)
    forward = OwnMotion(velocity_xy=(0.07, 0.0))
    scores = unseen_sector_scores(pose, forward, cov, 0.0, params.risk, LIMITS)
    assert scores[0] > scores[3] > scores[5]                  # ahead > left side > behind-left
    assert scores[3] == pytest.approx(params.risk_reach_m - 2.0 * HW.body_radius_m)
    for t in (0.0, 0.1, 0.2):
        cov.observe(t, pose, 0.0)
    swept = unseen_sector_scores(pose, forward, cov, 0.2, params.risk, LIMITS)
    # swept: clear 2.5 m, an unseen robot 0.8 m closer within 8 s, this robot 0.56 m closer
    assert swept[0] == pytest.approx(params.risk_reach_m - (2.5 - 0.8 - 0.56))
    later = unseen_sector_scores(pose, forward, cov, 10.2, params.risk, LIMITS)
    assert later[0] == pytest.approx(swept[0] + 0.1 * 10.0)


def test_search_parameters_are_validated():
    assert BtParams.from_dict({"search": {"sectors": 16}}).search.sectors == 16
    for bad in ({"sectors": 2.5}, {"enabled": "yes"}, {"unknown_speed_m_s": 0.0}, {"fov_margin_rad": -0.1}):
        with pytest.raises(ConfigError, match="search"):
            BtParams.from_dict({"search": bad})
    with pytest.raises(Exception, match="sector_count"):
        BtParams.from_dict({"search": {"sector_count": 12}})
    assert not BtParams.from_dict({"target_policy": "closest"}).searching


class World:
    """This robot (id 1) on a straight plan, the others on straight lines; camera, servo and tree."""

    def __init__(self, params, start, velocity, others, camera_range_m=2.5):
        self.start, self.velocity = start, velocity
        self.others = others                          # id -> (x0, y0, vx, vy)
        self.range_m = camera_range_m
        end = (start[0] + velocity[0] * 60.0, start[1] + velocity[1] * 60.0, start[2])
        plan = VirtualRobot([Segment(type="line", start=start, end=end, v_m_s=math.hypot(*velocity))])
        self.tree = PerceptionTree(params, SCENARIO.landmarks.items, HW, robot_id=1, static_ids=[4],
                                   arena=SCENARIO.arena)
        self.tree.inputs.set_own_motion(OwnMotion(plan, start_s=0.0))
        self.theta_p = 0.0
        self.goal = 0.0
        self.first_seen = {}                          # id -> (t, distance m)
        self.actives = []

    def pose(self, t):
        return (self.start[0] + self.velocity[0] * t, self.start[1] + self.velocity[1] * t, self.start[2])

    def position(self, robot_id, t):
        x0, y0, vx, vy = self.others[robot_id]
        return (x0 + vx * t, y0 + vy * t)

    def distance(self, robot_id, t):
        p, q = self.pose(t), self.position(robot_id, t)
        return math.hypot(p[0] - q[0], p[1] - q[1])

    def image(self, t):
        pose = self.pose(t)
        for robot_id in self.others:
            x, y = self.position(robot_id, t)
            point = point_in_base(pose, (x, y, HW.hexagon.center_z_m))
            bearing = camera_bearing(point, self.theta_p, HW)
            if abs(bearing) < half_fov_rad(HW.camera) and self.distance(robot_id, t) <= self.range_m:
                self.first_seen.setdefault(robot_id, (t, self.distance(robot_id, t)))
                self.tree.inputs.add_sighting(DeviceSighting(robot_id, t, bearing, self.distance(robot_id, t),
                                                             self.theta_p, (x, y), SMALL))

    def run(self, t_end_s, dt_s=0.01):
        t, next_image, next_tick = 0.0, 0.0, 0.0
        while t < t_end_s:
            if t >= next_image - 1e-9:
                self.image(t)
                next_image += 1.0 / HW.camera.rate_hz
            if t >= next_tick - 1e-9:
                self.tree.inputs.set_pose(*self.pose(t))
                goal, active = self.tree.tick(t)
                self.goal = self.goal if goal is None else goal
                self.actives.append((t, active))
                next_tick += 0.1
            step = HW.servo.max_speed_rad_s * dt_s
            self.theta_p += min(max(self.goal - self.theta_p, -step), step)
            self.tree.inputs.set_platform_angle(self.theta_p)
            t += dt_s
        return self

    def time_within(self, robot_id, distance_m, t_end_s):
        return next((0.01 * k for k in range(int(t_end_s / 0.01)) if self.distance(robot_id, 0.01 * k) < distance_m),
                    None)


# This robot drives +x along y = 1.5 at 0.07 m/s; static robot 4 stands 0.6 m left of its path
# (the wall side: seen with the landmarks, then the risk policy's and the paper's target); robot 5
# comes from the right (-y side) at 0.07 m/s towards the same crossing, never seen before the run.
CROSSING = dict(start=(0.5, 1.5, 0.0), velocity=(0.07, 0.0),
                others={4: (1.3, 2.1, 0.0, 0.0), 5: (2.3, 0.25, 0.0, 0.07)})
# Robot 5 starts out of camera range (3.3 m) behind the right side and closes in later.
LATE = dict(start=(0.5, 1.5, 0.0), velocity=(0.07, 0.0),
            others={4: (1.3, 2.1, 0.0, 0.0), 5: (3.6, 0.3, -0.03, 0.06)})


@pytest.mark.parametrize("case", [CROSSING, LATE], ids=["crossing_in_range", "entering_range_later"])
def test_the_search_finds_a_robot_approaching_from_the_side_before_it_is_within_R(case):
    world = World(BtParams(), **case).run(30.0)
    within_R = world.time_within(5, R_M, 30.0)
    assert within_R is not None                               # the case is a real encounter
    assert 5 in world.first_seen
    t_seen, d_seen = world.first_seen[5]
    assert t_seen < within_R and d_seen > R_M + 0.2           # known well before it matters
    in_range = world.time_within(5, 2.5, 30.0)
    # bounded: a side sector just swept is due again after (2.5 - 0.8 - R + yield) / 0.1 = 12 s;
    # plus at most a landmark phase (5 s) and a tracking phase (5 s) before the search runs
    assert t_seen - in_range <= 12.0 + 5.0 + 5.0
    assert any(active == b.LOOK_UNSEEN for _, active in world.actives)
    assert 4 in world.first_seen                              # the static robot is still looked at


@pytest.mark.parametrize("params", [BtParams(target_policy="closest"),
                                    BtParams.from_dict({"search": {"enabled": False}})], ids=["paper", "no_search"])
def test_without_the_search_the_side_robot_is_found_late_or_never(params):
    """The same encounter, the tree without the search: attention goes to the robot already known."""
    world = World(params, **CROSSING).run(30.0)
    within_R = world.time_within(5, R_M, 30.0)
    assert 5 not in world.first_seen or world.first_seen[5][0] >= within_R
