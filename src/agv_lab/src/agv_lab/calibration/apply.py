"""A calibration folder: the tools' outputs for one lab, loaded by the robots' side of a run (no ROS).

``run_experiment --calibration DIR`` gives the estimators (aruco, ekf, bt, control: everything that
reads ``robotN/robot`` and ``/scenario``) the CALIBRATED files while the simulator keeps building
the lab it was given (its nominal robot.yaml and scenario with the ``imperfections`` block: the
truth). DIR holds:

- ``robot<N>.yaml`` for each robot N of the scenario (or one ``robot.yaml`` for all): robot.yaml
  as the tools write it (camera K and D, camera mount, ``device.marker_offsets`` of every robot's
  markers, wheel radius and separation);
- optionally ``scenario.yaml``: a scenario whose landmark block was surveyed (survey_landmarks
  --out); its ``landmarks`` block replaces the run's. Absent: the run's landmark block (nominal).

``estimator_scenario`` is the run's scenario as the robots see it: the surveyed landmark block and
no ``imperfections`` block (the block is how the simulator draws its truth; no estimator reads it).
"""
import copy
import os

from agv_common import config


class CalibrationDirError(ValueError):
    """The folder misses a file a run needs, or a file does not fit the run's scenario."""


SCENARIO_FILE = "scenario.yaml"


def robot_file(directory, robot_id):
    """The calibrated robot.yaml of robot ``robot_id`` in ``directory``: robot<N>.yaml, else robot.yaml."""
    for name in ("robot%d.yaml" % robot_id, "robot.yaml"):
        path = os.path.join(directory, name)
        if os.path.isfile(path):
            return os.path.abspath(path)
    raise CalibrationDirError("calibration folder %s has neither robot%d.yaml nor robot.yaml" % (directory, robot_id))


def robot_files(directory, robot_ids):
    """{robot id: calibrated robot.yaml path}, each file checked (config.robot_from_dict)."""
    if not os.path.isdir(directory):
        raise CalibrationDirError("no calibration folder %s" % directory)
    out = {}
    for rid in robot_ids:
        path = robot_file(directory, rid)
        try:
            config.robot_from_dict(config.load_yaml(path))
        except (config.ConfigError, OSError, ValueError) as err:
            raise CalibrationDirError("%s: %s" % (path, err)) from err
        out[int(rid)] = path
    return out


def estimator_scenario(scenario_dict, directory):
    """(the scenario dict the robots load, where its landmark block came from): the run's scenario
    with DIR/scenario.yaml's landmark block (when the file exists) and without ``imperfections``."""
    out = copy.deepcopy(scenario_dict)
    out.pop("imperfections", None)
    path = os.path.join(directory, SCENARIO_FILE)
    source = "the run's scenario (no %s in %s)" % (SCENARIO_FILE, directory)
    if os.path.isfile(path):
        surveyed = config.load_yaml(path)
        if "landmarks" not in surveyed:
            raise CalibrationDirError("%s has no landmarks block" % path)
        want = sorted(int(item["id"]) for item in scenario_dict["landmarks"]["items"])
        have = sorted(int(item["id"]) for item in surveyed["landmarks"]["items"])
        if want != have:
            raise CalibrationDirError("%s surveys landmarks %s, the run's scenario has %s" % (path, have, want))
        out["landmarks"] = copy.deepcopy(surveyed["landmarks"])
        source = os.path.abspath(path)
    try:
        config.scenario_from_dict(out)
    except (config.ConfigError, ValueError, KeyError) as err:
        raise CalibrationDirError("the calibrated scenario is invalid: %s" % err) from err
    return out, source
