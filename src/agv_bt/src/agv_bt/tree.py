"""The perception tree of the paper's Fig. 2 (SPEC Sec. 11) and a driver that ticks it (no ROS).

    Root (repeat forever)
    └── Sequence 1 (memory)
        ├── Look towards Landmarks
        └── Fallback (memory)
            ├── [Search (memory): Unseen Sector at Risk -> Look towards Unseen Sector]   risk + search.enabled
            ├── Sequence 2 (memory): Robot Detected = 1 -> Look towards Closest Robot
            └── Sequence 3 (memory): Robot Detected = 0 -> Look straight

Every composite keeps its memory, so a running action is not re-checked by the conditions in
front of it: each hold (5 s) runs to its end unless the action itself fails. With
``target_policy: risk`` (issue 22) "Look towards Closest Robot" tracks the remembered robot of the
highest risk score (agv_bt.risk) and "Look towards Landmarks" ends early once the EKF no longer
needs it or a robot's risk is high (behaviours.LookTowardsLandmarks). With ``search.enabled`` (risk
only) the Fallback first tries the search branch: when a sector where a robot not seen yet could be
scores higher than every remembered robot (agv_bt.search, agv_bt.risk.unseen_sector_scores), the
camera sweeps it; otherwise the paper's two branches.
"""
import py_trees

from agv_apf_control.robot_tracker import RobotTracker
from agv_bt import behaviours, inputs
from agv_bt.pid import servo_limits_rad
from agv_bt.search import Coverage

REPEAT_FOREVER = -1  # py_trees.decorators.Repeat: never stop after any number of successes


def create_root(params, landmarks, hardware, namespace=inputs.NAMESPACE, diamond_side_m=None):
    """Root behaviour of the tree for ``BtParams``, the scenario's landmarks and ``RobotHardware``;
    ``diamond_side_m``: the diamonds' side (m; 3 x the scenario's square_length_m), or None to skip the
    check that a landmark fits the image (agv_bt.aiming.diamond_fits).

    Needs no robot and no ROS: ``py_trees.display.ascii_tree(create_root(...))`` renders it.
    """
    limits = servo_limits_rad(hardware.servo, params.servo_margin_rad)
    ns = namespace
    sequence_2 = py_trees.composites.Sequence("Sequence 2", memory=True, children=[
        behaviours.RobotDetected(params, expected=True, namespace=ns),
        behaviours.LookTowardsClosestRobot(params, limits, hardware, ns)])
    sequence_3 = py_trees.composites.Sequence("Sequence 3", memory=True, children=[
        behaviours.RobotDetected(params, expected=False, namespace=ns),
        behaviours.LookStraight(params, ns)])
    branches = [sequence_2, sequence_3]
    if params.searching:
        branches.insert(0, py_trees.composites.Sequence("Search", memory=True, children=[
            behaviours.UnseenSectorAtRisk(params, limits, ns),
            behaviours.LookTowardsUnseenSector(params, limits, hardware, ns)]))
    fallback = py_trees.composites.Selector("Fallback", memory=True, children=branches)
    sequence_1 = py_trees.composites.Sequence("Sequence 1", memory=True, children=[
        behaviours.LookTowardsLandmarks(params, landmarks, hardware, limits, ns, diamond_side_m), fallback])
    return py_trees.decorators.Repeat("Root", child=sequence_1, num_success=REPEAT_FOREVER)


class PerceptionTree:
    """The tree plus its input writer; ``tick(now_s)`` returns (goal angle rad or None, active name).

    The ROS node calls ``tick`` from its timer with ROS time, the tests with a fake clock.
    """

    def __init__(self, params, landmarks, hardware, robot_id=-1, static_ids=(), arena=None,
                 namespace=inputs.NAMESPACE, diamond_side_m=None):
        """``robot_id``: this robot (never tracked); ``static_ids``: robots the scenario declares static;
        ``arena``: agv_common.config.Arena (the search's bound on where an unseen robot can be) or None;
        ``diamond_side_m``: as for create_root;
        ``namespace``: the blackboard namespace of this tree's keys (one per tree when several share a
        process, e.g. agv_bt.closed_loop; py_trees' blackboard is global)."""
        self.params = params
        coverage = None
        if params.searching:
            rb = hardware.body_radius_m        # robot centres stay one body radius inside the arena
            free = None if arena is None else (arena.x_min + rb, arena.x_max - rb, arena.y_min + rb, arena.y_max - rb)
            coverage = Coverage(params.search.coverage(hardware), free)
        self.inputs = inputs.InputWriter(RobotTracker(robot_id, None, static_ids, params.tracker(hardware)),
                                         coverage=coverage, namespace=namespace)
        self.root = create_root(params, landmarks, hardware, namespace, diamond_side_m)
        self.cycle = self.root.decorated
        self.tree = py_trees.trees.BehaviourTree(self.root)
        self.tree.setup(timeout=params.tick_period_s)
        self.last_now_s = None

    def retune(self, params):
        """Live parameters (agv_bt.params.retune: only tunable keys differ): every behaviour holding the
        parameters gets the new ones, the timed phases their lengths, the PID its gains; the tree's state
        (running phase, tracked robots, PID integral) is kept."""
        self.params = params
        for behaviour in self.root.iterate():
            if hasattr(behaviour, "params"):
                behaviour.params = params
            if hasattr(behaviour, "retune"):
                behaviour.retune(params)

    def tracked_robot(self):
        """The robot "Look towards Closest Robot" follows now (its id), or None when another action runs."""
        tip = self.root.tip()
        return tip.target_id if isinstance(tip, behaviours.LookTowardsClosestRobot) else None

    def restart(self):
        """Time went back (a simulation restarted, a bag looped): stop every behaviour so the
        next tick starts the cycle afresh, and forget the sightings stamped in the old timeline."""
        self.root.stop(py_trees.common.Status.INVALID)
        self.inputs.forget_robots()

    def tick(self, now_s):
        """One tick at ``now_s`` (s). When the cycle (Sequence 1) ends with it, by SUCCESS or
        FAILURE, the tree is ticked once more at the same time, so the next cycle's first action
        already sets this step's goal (no tick is lost with a stale goal at the wrap-around)."""
        if self.last_now_s is not None and now_s < self.last_now_s:
            self.restart()
        self.last_now_s = now_s
        self.inputs.set_now(now_s)
        self.inputs.observe_view()
        self.tree.tick()
        if self.cycle.status != py_trees.common.Status.RUNNING:
            self.tree.tick()
        return self.inputs.outputs()

    def ascii(self, show_status=False):
        return py_trees.display.ascii_tree(self.root, show_status=show_status)
