"""/sim/occlusions: the JSON document is validated, and the cameras stop drawing what it hides."""
import math

import numpy as np
import pytest


from agv_sim.hardware import SimRobot
from agv_sim.occlusion import OcclusionError, Occlusions, parse_occlusions
from agv_sim.params import SimParams
from agv_sim.render import CameraRenderer
from agv_sim.world import RobotState


def test_document_forms_and_per_observer_rules():
    occ = parse_occlusions('{"rules": [{"landmarks": [4]}, {"robots": [1, 3], "observers": [2]}]}')
    assert occ.hidden_for(2) == (frozenset({4}), frozenset({1, 3}))
    assert occ.hidden_for(1) == (frozenset({4}), frozenset())
    single = parse_occlusions('{"robots": [2]}')
    assert single.hidden_for(7) == (frozenset(), frozenset({2}))
    assert parse_occlusions("") == parse_occlusions("{}") == Occlusions()
    assert Occlusions().hidden_for(1) == (frozenset(), frozenset())


@pytest.mark.parametrize("text", ['[1, 2]', 'not json', '{"landmark": [1]}', '{"robots": ["1"]}',
                                  '{"robots": 3}', '{"robots": [true]}', '{"rules": [1]}',
                                  '{"rules": [], "robots": [1]}'])
def test_malformed_documents_are_refused(text):
    with pytest.raises(OcclusionError):
        parse_occlusions(text)


def test_hidden_landmark_is_not_drawn(hw, scenario):
    r = CameraRenderer(hw, scenario)
    pose = (1.3, 2.0, math.pi / 2.0)        # 1 m in front of landmark 2 (x 1.3 on the wall y = 3)
    shown, covered = [], []
    img_shown = r.render_from_pose(pose, 0.0, [], drawn=shown)
    img_covered = r.render_from_pose(pose, 0.0, [], drawn=covered, hidden_landmarks={2})
    assert len([d for d in shown if d[0] == "landmark"]) >= 1
    T_lm2 = [d[1] for d in shown if d[0] == "landmark" and abs(d[1][0, 3] - 1.3) < 1e-9]
    assert len(T_lm2) == 1
    assert not [d for d in covered if d[0] == "landmark" and abs(d[1][0, 3] - 1.3) < 1e-9]
    # the covered diamond's black modules are gone: the image around the wall centre is background
    diff = np.abs(img_shown.astype(int) - img_covered.astype(int))
    assert diff.max() > 100
    assert len([d for d in covered if d[0] == "landmark"]) == len([d for d in shown if d[0] == "landmark"]) - 1


def test_sim_robot_hides_robots_only_for_the_listed_observer(hw, scenario):
    robot = SimRobot(1, hw, scenario, SimParams())
    robot.drive.pose = (1.0, 1.0, 0.0)                 # looking along +x
    robot.update_others([RobotState(2, 0.0, 1.8, 1.0, math.pi)])   # 0.8 m straight ahead
    seen = robot.render(0.0, noisy=False)
    robot.set_occlusions(parse_occlusions('{"robots": [2], "observers": [3]}'))
    assert np.array_equal(robot.render(0.0, noisy=False), seen)    # rule for another observer
    robot.set_occlusions(parse_occlusions('{"robots": [2], "observers": [1]}'))
    hidden = robot.render(0.0, noisy=False)
    empty = SimRobot(1, hw, scenario, SimParams())
    empty.drive.pose = robot.drive.pose
    assert np.array_equal(hidden, empty.render(0.0, noisy=False))  # as if robot 2 were not there
    assert np.abs(seen.astype(int) - hidden.astype(int)).max() > 100
    robot.set_occlusions(parse_occlusions("{}"))
    assert np.array_equal(robot.render(0.0, noisy=False), seen)
