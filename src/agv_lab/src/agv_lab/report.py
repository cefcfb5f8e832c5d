"""From a bag to results/<run>/: metrics.json, the Figure 8 panels and report.md (no rospy).

``evaluate_bag`` is what ``scripts/evaluate BAG`` and ``scripts/run_experiment`` call.
Settings come from ``config/evaluation.yaml`` (``EvaluationConfig``), the robot's body radius from
``config/robot.yaml`` and the APF radii r, R from ``agv_apf_control/config/control.yaml``.
"""
import json
import math
import os
from dataclasses import dataclass
from typing import Dict

from agv_common import config

from agv_lab import evaluation, figures


@dataclass(frozen=True)
class EvaluationConfig:
    """config/evaluation.yaml, validated. Bounds are the issue's acceptance criteria."""
    sample_dt_s: float
    figure_dpi: int
    apf_params_file: str
    apf_r_key: str
    apf_R_key: str
    apf_memory_key: str
    bounds: Dict[str, float]
    perception: evaluation.PerceptionParams
    stall: evaluation.StallParams
    leader_end: evaluation.LeaderEndParams

    @staticmethod
    def from_dict(d, base_dir):
        where = "evaluation"
        bounds = config._get(d, "done_criteria", where)
        for key in ("ekf_rmse_xy_m", "track_final_m", "min_distance_m", "landmark_phase_fix_fraction",
                    "tracking_target_fraction"):
            config._positive(bounds, key, where + ".done_criteria")
        path = str(config._get(d, "apf_params_file", where))
        return EvaluationConfig(config._positive(d, "sample_dt_s", where),
                                int(config._positive(d, "figure_dpi", where)),
                                os.path.normpath(os.path.join(base_dir, path)), str(config._get(d, "apf_r_key", where)),
                                str(config._get(d, "apf_R_key", where)), str(config._get(d, "apf_memory_key", where)),
                                {k: float(v) for k, v in bounds.items()},
                                perception_params(config._get(d, "perception", where), base_dir),
                                stall_params(config._get(d, "stall", where)),
                                leader_end_params(config._get(d, "leader_end", where)))


def default_evaluation_path():
    return os.path.join(config.config_dir_of("agv_lab"), "evaluation.yaml")   # source tree or install space


def load_evaluation_config(path=None):
    path = path or default_evaluation_path()
    return EvaluationConfig.from_dict(config.load_yaml(path), os.path.dirname(os.path.abspath(path)))


def perception_params(d, base_dir):
    """evaluation.yaml's ``perception`` section; the memory comes from the BT's own parameter file."""
    where = "evaluation.perception"
    actions = config._get(d, "actions", where)
    bt_file = os.path.normpath(os.path.join(base_dir, str(config._get(d, "bt_params_file", where))))
    bt = config.load_yaml(bt_file)
    memory = config._positive(bt, str(config._get(d, "memory_key", where)), bt_file)
    policy = str(bt.get(str(config._get(d, "policy_key", where)), "closest"))
    settle = float(config._get(d, "settle_s", where, float))
    return evaluation.PerceptionParams(*(str(config._get(actions, k, where + ".actions"))
                                         for k in ("landmarks", "tracking", "straight")), settle, memory, policy)


def scenario_bounds(bounds, scenario_dict):
    """The acceptance bounds with a scenario's own ``done_criteria`` overrides (each commented with its reason
    in the scenario file; run_experiment --check rejects unknown keys)."""
    out = dict(bounds)
    out.update({k: float(v) for k, v in (scenario_dict.get("done_criteria") or {}).items()})
    return out


def leader_end_params(d):
    where = "evaluation.leader_end"
    return evaluation.LeaderEndParams(config._positive(d, "window_s", where),
                                      float(config._get(d, "min_speed_m_s", where, float)))


def stall_params(d):
    where = "evaluation.stall"
    return evaluation.StallParams(*(config._positive(d, k, where)
                                    for k in ("window_s", "min_motion_m", "leader_distance_m")))


def apf_radii(cfg):
    """(r, R) in m from the controller's parameter file."""
    d = config.load_yaml(cfg.apf_params_file)
    return (config._positive(d, cfg.apf_r_key, cfg.apf_params_file),
            config._positive(d, cfg.apf_R_key, cfg.apf_params_file))


def encounter_params(cfg):
    """Who saw whom before an encounter: R and the obstacle memory from the controller's parameter file."""
    d = config.load_yaml(cfg.apf_params_file)
    return evaluation.EncounterParams(apf_radii(cfg)[1],
                                      config._positive(d, cfg.apf_memory_key, cfg.apf_params_file))


def figure_context(scenario, hardware, cfg):
    r, R = apf_radii(cfg)
    a = scenario.arena
    return figures.FigureContext(r, R, hardware.body_radius_m,
                                 [(lm.id, lm.x, lm.y) for lm in scenario.landmarks.items],
                                 (a.x_min, a.x_max, a.y_min, a.y_max), cfg.figure_dpi)


def _json_clean(value):
    """NaN/inf -> None so that metrics.json is strict JSON."""
    if isinstance(value, dict):
        return {k: _json_clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_clean(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_metrics(metrics, path):
    with open(path, "w") as stream:
        json.dump(_json_clean(metrics), stream, indent=2, sort_keys=False)
        stream.write("\n")


def report_markdown(metrics, checks, figure_paths, out_dir, bag_name):
    rows = evaluation.summary_rows(metrics)
    rtf = metrics.get("real_time_factor")
    lines = ["# Experiment %s" % metrics["scenario"], "",
             "Bag: `%s`; evaluated time %.1f s (from the start signal); real-time factor %s." % (
                 bag_name, metrics["duration_s"], "-" if rtf is None or not math.isfinite(rtf) else "%.2f" % rtf),
             "", "## Metrics", "", evaluation.format_table(rows, markdown=True), "",
             "Position errors against ground truth (OptiTrack or the simulator's truth); tracking error is the "
             "true robot position against its virtual robot; contact = centre distance below two body radii.",
             "", evaluation.format_table(evaluation.perception_rows(metrics), evaluation.PERCEPTION_HEADER,
                                         markdown=True), "",
             "Where the camera looks (issue 7), per robot over the evaluated window: images of the first `settle_s` "
             "(config/evaluation.yaml) of each phase are not counted; the tracked robot of a phase is the closest at "
             "its start of those seen within agv_bt's `detection_memory_s` before it (agv_bt `target_policy: "
             "risk`: the robot detected in most of the phase's images).",
             "", "## Acceptance (issues 7, 8)", ""]
    lines += ["- %s: %s (%s)" % (name, "PASS" if ok else "FAIL", text) for name, ok, text in checks]
    lines += ["", "## Figure 8", ""]
    combined = [p for p in figure_paths if os.path.basename(p) == "fig8.png"]
    lines += ["![combined](%s)" % os.path.relpath(p, out_dir) for p in combined]
    lines += ["", "Panels: " + ", ".join("[%s](%s)" % (os.path.basename(p)[5:-4], os.path.relpath(p, out_dir))
                                         for p in figure_paths if p not in combined), ""]
    return "\n".join(lines)


def evaluate_bag(bag_path, out_dir, scenario_path, robot_path, cfg=None, real_time_factor=None, extra=None):
    """Evaluate one bag into ``out_dir``; returns (metrics dict, acceptance checks)."""
    from agv_lab import bag_io
    cfg = cfg or load_evaluation_config()
    scenario, hardware = config.load_scenario(scenario_path), config.load_robot(robot_path)
    run = bag_io.read_bag(bag_path, scenario)
    params = evaluation.EvalParams(hardware.body_radius_m, cfg.sample_dt_s, cfg.perception, encounter_params(cfg),
                                   cfg.stall, cfg.leader_end)
    metrics = evaluation.evaluate(run, params, real_time_factor, extra)
    checks = evaluation.check_done_criteria(metrics, scenario_bounds(cfg.bounds, config.load_yaml(scenario_path)))
    os.makedirs(out_dir, exist_ok=True)
    write_metrics(metrics, os.path.join(out_dir, "metrics.json"))
    paths = figures.write_figures(run, figure_context(scenario, hardware, cfg), os.path.join(out_dir, "figures"))
    with open(os.path.join(out_dir, "report.md"), "w") as stream:
        stream.write(report_markdown(metrics, checks, paths, out_dir, os.path.basename(bag_path)))
    return metrics, checks
