"""The panels of the paper's Figure 8 (SPEC Sec. 12) from a ``RunData``, drawn with matplotlib (Agg).

Panel letters follow the paper: a all paths; b first moving robot with the static robot it passes
and its activation region; c second moving robot with its virtual robot; d all robots with the
activation regions; e-f / l-m APF components, g-i / n-p global x, y, theta errors, j-k / q-r v and
omega of the first / second moving robot; s, u their landmark detections; t, v their detections
of other robots. Each panel is a function ``panel_X(ax, run, ctx)``.
"""
import math
import os
from dataclasses import dataclass
from typing import Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from agv_common.angles import angle_diff  # noqa: E402

from agv_lab.evaluation import PoseSeries, RobotRun, RunData, Series, pairwise_distance  # noqa: E402


@dataclass(frozen=True)
class FigureContext:
    """What the panels need besides the run: APF radii r, R (m, SPEC Eq. 50), body radius (m),
    landmark centres [(id, x, y)] (m), arena (x_min, x_max, y_min, y_max) (m), dpi."""
    apf_r_m: float
    apf_R_m: float
    body_radius_m: float
    landmarks: Sequence[Tuple[int, float, float]]
    arena: Tuple[float, float, float, float]
    dpi: int


def moving_ids(run):
    return [rid for rid, r in sorted(run.robots.items()) if r.moving]


def static_ids(run):
    return [rid for rid, r in sorted(run.robots.items()) if not r.moving]


def _color(rid):
    return "C%d" % ((rid - 1) % 10)


def _arena(ax, ctx):
    x0, x1, y0, y1 = ctx.arena
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.6", lw=0.8)
    for lid, x, y in ctx.landmarks:
        ax.plot(x, y, "ks", ms=5)
        ax.annotate("L%d" % lid, (x, y), textcoords="offset points", xytext=(0, -10), ha="center", fontsize=6)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _paths(ax, robot, label=True):
    c = _color(robot.robot_id)
    name = "robot%d" % robot.robot_id
    if len(robot.virtual):
        ax.plot(robot.virtual.x, robot.virtual.y, "--", color=c, lw=0.8, label=name + " virtual" if label else None)
    if len(robot.ekf):
        ax.plot(robot.ekf.x, robot.ekf.y, "-", color=c, lw=1.2, label=name + " EKF" if label else None)
    if len(robot.truth):
        ax.plot(robot.truth.x, robot.truth.y, ":", color="k", lw=0.8, label=name + " truth" if label else None)


def _circle(ax, x, y, radius, color, style):
    a = np.linspace(0.0, 2.0 * math.pi, 90)
    ax.plot(x + radius * np.cos(a), y + radius * np.sin(a), style, color=color, lw=0.8)


def _regions(ax, robot, ctx, t=None):
    """Body, r and R circles of a robot at its true pose at time t (its last pose when t is None)."""
    if not len(robot.truth):
        return
    k = -1 if t is None else int(np.argmin(np.abs(robot.truth.t - t)))
    x, y, c = robot.truth.x[k], robot.truth.y[k], _color(robot.robot_id)
    _circle(ax, x, y, ctx.body_radius_m, c, "-")
    _circle(ax, x, y, ctx.apf_r_m, c, "--")
    _circle(ax, x, y, ctx.apf_R_m, c, ":")
    ax.annotate("%d" % robot.robot_id, (x, y), ha="center", va="center", fontsize=7)


def panel_a(ax, run, ctx):
    _arena(ax, ctx)
    for robot in run.robots.values():
        _paths(ax, robot)
        if not robot.moving and len(robot.truth):
            _circle(ax, robot.truth.x[-1], robot.truth.y[-1], ctx.body_radius_m, _color(robot.robot_id), "-")
    ax.set_title("(a) paths: virtual --, EKF -, truth :")


def _nearest_static(run, rid):
    best, best_d = None, float("inf")
    for sid in static_ids(run):
        _, d = pairwise_distance(run.robots[rid].truth, run.robots[sid].truth, run.start_time_s, run.end_time_s, 0.1)
        if len(d) and np.min(d) < best_d:
            best, best_d = sid, float(np.min(d))
    return best


def panel_b(ax, run, ctx):
    ids = moving_ids(run)
    _arena(ax, ctx)
    if not ids:
        return
    _paths(ax, run.robots[ids[0]])
    sid = _nearest_static(run, ids[0])
    if sid is not None:
        _regions(ax, run.robots[sid], ctx)
    ax.set_title("(b) robot%d and static robot%s" % (ids[0], sid))


def panel_c(ax, run, ctx):
    ids = moving_ids(run)
    _arena(ax, ctx)
    if len(ids) > 1:
        _paths(ax, run.robots[ids[1]])
        ax.set_title("(c) robot%d and virtual robot%d" % (ids[1], ids[1]))


def panel_d(ax, run, ctx):
    _arena(ax, ctx)
    ids = moving_ids(run)
    t_meet = None
    if len(ids) > 1:
        t, d = pairwise_distance(run.robots[ids[0]].truth, run.robots[ids[1]].truth,
                                 run.start_time_s, run.end_time_s, 0.1)
        t_meet = float(t[np.argmin(d)]) if len(d) else None
    for robot in run.robots.values():
        _paths(ax, robot, label=False)
        _regions(ax, robot, ctx, t_meet if robot.moving else None)
    ax.set_title("(d) activation regions r, R (moving: closest approach)")


def _time_panel(ax, title, ylabel):
    ax.set_title(title)
    ax.set_xlabel("t - t_start [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, lw=0.3)


def panel_apf(ax, robot, channel, letter):
    if len(robot.control):
        ax.plot(robot.control.t, robot.control.values[channel], color=_color(robot.robot_id), lw=1.0)
    _time_panel(ax, "(%s) robot%d APF %s" % (letter, robot.robot_id, channel[-1]), "dV/d%s" % channel[-1])


def tracking_error_xyt(robot):
    """Global tracking error virtual - truth (x m, y m, theta rad) at the virtual robot's stamps."""
    x, y, th = robot.truth.at(robot.virtual.t)
    return robot.virtual.t, robot.virtual.x - x, robot.virtual.y - y, angle_diff(robot.virtual.theta, th)


def panel_error(ax, robot, index, letter):
    t, ex, ey, eth = tracking_error_xyt(robot)
    values = (ex, ey, np.degrees(eth))[index]
    ax.plot(t, values, color=_color(robot.robot_id), lw=1.0)
    name = ("x", "y", "theta")[index]
    _time_panel(ax, "(%s) robot%d error %s" % (letter, robot.robot_id, name), "[deg]" if index == 2 else "[m]")


def panel_command(ax, robot, channel, letter):
    if len(robot.control):
        ax.plot(robot.control.t, robot.control.values[channel], color=_color(robot.robot_id), lw=1.0)
    _time_panel(ax, "(%s) robot%d %s" % (letter, robot.robot_id, channel),
                "[m/s]" if channel == "v" else "[rad/s]")


def panel_detections(ax, series, robot_id, what, letter):
    if len(series):
        ax.plot(series.t, series.values["id"], "|", color=_color(robot_id), ms=6)
    _time_panel(ax, "(%s) robot%d: %s seen" % (letter, robot_id, what), what + " id")


def shift_time(run, t0):
    """A copy of the run with every time stamp minus t0 (s): the panels count from the start signal,
    which also keeps a real robots' bag (wall-clock stamps) readable."""
    def pose(p):
        return PoseSeries(p.t - t0, p.x, p.y, p.theta)

    def series(s):
        return Series(s.t - t0, s.values)
    robots = {rid: RobotRun(rid, r.moving, pose(r.truth), pose(r.ekf), pose(r.virtual), series(r.control),
                            series(r.landmarks_seen), series(r.devices_seen)) for rid, r in run.robots.items()}
    return RunData(run.scenario, run.start_time_s - t0, run.end_time_s - t0, robots, run.sim_contact_count)


def panels(run, ctx):
    """[(letter, draw(ax))] of every panel a..v, in the paper's order (times relative to the start signal)."""
    run = shift_time(run, run.start_time_s)
    out = [("a", lambda ax: panel_a(ax, run, ctx)), ("b", lambda ax: panel_b(ax, run, ctx)),
           ("c", lambda ax: panel_c(ax, run, ctx)), ("d", lambda ax: panel_d(ax, run, ctx))]
    letters = {0: ("efghijk", "s", "t"), 1: ("lmnopqr", "u", "v")}
    for k, rid in enumerate(moving_ids(run)[:2]):
        robot, (lt, ls, lv) = run.robots[rid], letters[k]
        out += [(lt[0], lambda ax, r=robot, c=lt[0]: panel_apf(ax, r, "apf_x", c)),
                (lt[1], lambda ax, r=robot, c=lt[1]: panel_apf(ax, r, "apf_y", c))]
        out += [(lt[2 + i], lambda ax, r=robot, i=i, c=lt[2 + i]: panel_error(ax, r, i, c)) for i in range(3)]
        out += [(lt[5], lambda ax, r=robot, c=lt[5]: panel_command(ax, r, "v", c)),
                (lt[6], lambda ax, r=robot, c=lt[6]: panel_command(ax, r, "omega", c))]
        out += [(ls, lambda ax, r=robot, c=ls: panel_detections(ax, r.landmarks_seen, r.robot_id, "landmark", c)),
                (lv, lambda ax, r=robot, c=lv: panel_detections(ax, r.devices_seen, r.robot_id, "robot", c))]
    firsts = [r.truth.t[0] for r in run.robots.values() if len(r.truth)]
    span = (min(firsts + [run.start_time_s]), run.end_time_s)
    return sorted([(k, _with_start_line(k, draw, run.start_time_s, span)) for k, draw in out], key=lambda p: p[0])


def _with_start_line(letter, draw, start_s, span):
    """Time panels share the run's time span and get a dashed vertical line at the start signal."""
    if letter in "abcd":
        return draw

    def wrapped(ax):
        draw(ax)
        ax.axvline(start_s, color="0.5", lw=0.6, ls="--")
        ax.set_xlim(*span)
    return wrapped


def write_figures(run, ctx, out_dir):
    """One PNG per panel (fig8_<letter>.png) and the combined figure fig8.png; returns their paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    items = panels(run, ctx)
    for letter, draw in items:
        fig, ax = plt.subplots(figsize=(5, 3.6) if letter in "abcd" else (5, 2.6))
        draw(ax)
        if letter == "a":
            ax.legend(fontsize=5, loc="lower right", ncol=2)
        fig.tight_layout()
        path = os.path.join(out_dir, "fig8_%s.png" % letter)
        fig.savefig(path, dpi=ctx.dpi)
        plt.close(fig)
        paths.append(path)
    paths.append(_combined(items, ctx, os.path.join(out_dir, "fig8.png")))
    return paths


def _combined(items, ctx, path):
    cols = 4
    rows = 1 + int(math.ceil(max(len(items) - 4, 0) / cols))
    fig = plt.figure(figsize=(4.2 * cols, 3.4 + 2.4 * (rows - 1)))
    grid = fig.add_gridspec(rows, cols, height_ratios=[1.5] + [1.0] * (rows - 1))
    for k, (_, draw) in enumerate(items):
        ax = fig.add_subplot(grid[0, k] if k < 4 else grid[1 + (k - 4) // cols, (k - 4) % cols])
        draw(ax)
        ax.title.set_fontsize(8)
        ax.tick_params(labelsize=6)
        ax.xaxis.label.set_fontsize(7)
        ax.yaxis.label.set_fontsize(7)
    fig.tight_layout()
    fig.savefig(path, dpi=ctx.dpi)
    plt.close(fig)
    return path
