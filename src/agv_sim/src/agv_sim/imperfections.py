"""An imperfect lab: the errors a real lab has against its nominal numbers, drawn per robot (no ROS).

The scenario's optional ``imperfections`` block (off when absent or ``enabled: false``, as in the
paper scenario) makes the simulator's TRUTH differ from the nominal numbers every other node uses
(robot.yaml, the scenario's landmark block)::

    imperfections:
      enabled: true
      seed: 7                     # every draw below is seeded by (seed, robot or landmark id, kind)
      camera_info: robot_yaml     # robot_yaml: camera_info carries robot.yaml's K and D (nominal or
                                  #   calibrated); true: the true ones (a factory-calibrated camera)
      motion_blur_exposure_s: 0.0 # > 0: horizontal motion blur of (body + platform) yaw rate x fx x this
      spreads: {...}              # standard deviations of the draws (Spreads below; defaults stated there)

Each value is drawn from N(mean, spread) once per robot (per landmark for landmark poses), from
its own seeded stream, so every node of the simulator draws the same lab. The truth is for the
simulator and for evaluation only: no estimator reads this block.
"""
import dataclasses
import math
from dataclasses import dataclass, field, fields
from typing import Tuple

import numpy as np

from agv_common import device

from agv_sim.params import SimParamError

KINDS = {"camera": 1, "mount": 2, "markers": 3, "drive": 4, "servo": 5, "landmark": 6}


@dataclass(frozen=True)
class Spreads:
    """Standard deviations (and the lens's mean distortion) of the per-robot draws."""
    distortion_mean: Tuple[float, ...] = (-0.05, 0.03, 0.0, 0.0, 0.0)    # plumb_bob k1 k2 p1 p2 k3 of the lens
    distortion_std: Tuple[float, ...] = (0.02, 0.02, 0.0005, 0.0005, 0.0)  # ... spread per robot
    focal_std_frac: float = 0.01           # fx, fy: true = nominal * (1 + N(0, this)), each on its own
    principal_point_std_px: float = 3.0    # cx, cy: true = nominal + N(0, this)
    mount_xyz_std_m: float = 0.003         # camera optical centre in platform_link, each axis
    mount_rpy_std_rad: float = 0.01        # camera rotation about platform_link x, y, z (0.57 deg)
    marker_xyz_std_m: float = 0.002        # each device marker on its face: x, y in the face, z out of it
    marker_rpy_std_rad: float = 0.0175     # ... rotation about the face's x, y, z (1 deg)
    landmark_xyz_std_m: float = 0.01       # each diamond's centre against its surveyed (scenario) pose
    landmark_yaw_std_rad: float = 0.0175   # ... its normal heading (1 deg)
    wheel_radius_std_frac: float = 0.005   # each wheel: true = nominal * (1 + sim.yaml error + N(0, this))
    wheel_separation_std_frac: float = 0.01
    servo_zero_std_rad: float = 0.02       # true platform angle = the servo's reading + this offset


@dataclass(frozen=True)
class Imperfections:
    enabled: bool = False
    seed: int = 1
    camera_info: str = "robot_yaml"
    motion_blur_exposure_s: float = 0.0
    spreads: Spreads = field(default_factory=Spreads)


@dataclass(frozen=True)
class RobotTruth:
    """One robot as it really is. ``hardware``: config.RobotHardware with the true camera K, D
    and mount pose and the true marker placements (``marker_offsets``); its drive section
    stays nominal (the firmware's numbers), the true wheels are ``wheel_radius_error`` (left,
    right) and ``wheel_separation_error`` (fractions added to sim.yaml's drive errors)."""
    robot_id: int
    hardware: object
    wheel_radius_error: Tuple[float, float] = (0.0, 0.0)
    wheel_separation_error: float = 0.0
    servo_zero_rad: float = 0.0

    def T_base_camera(self, theta_p_true_rad):
        """The true optical frame in base_link at the true platform angle."""
        return device.T_base_camera(theta_p_true_rad, self.hardware)


def _floats(value, n, where):
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError) as err:
        raise SimParamError("parameter '%s' must be %d numbers" % (where, n)) from err
    if len(out) != n:
        raise SimParamError("parameter '%s' must be %d numbers" % (where, n))
    return out


def _dataclass_from(cls, d, where):
    if not isinstance(d, dict):
        raise SimParamError("parameter '%s' must be a mapping" % where)
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(d) - set(known))
    if unknown:
        raise SimParamError("unknown parameter(s) %s in '%s'" % (", ".join(unknown), where))
    default = cls()
    values = {}
    for key, raw in d.items():
        old = getattr(default, key)
        w = "%s.%s" % (where, key)
        if isinstance(old, tuple):
            values[key] = _floats(raw, len(old), w)
        elif isinstance(old, bool):
            values[key] = bool(raw)
        elif isinstance(old, int):
            values[key] = int(raw)
        elif isinstance(old, str):
            values[key] = str(raw)
        elif isinstance(old, float):
            try:
                values[key] = float(raw)
            except (TypeError, ValueError) as err:
                raise SimParamError("parameter '%s' must be a number" % w) from err
            if not math.isfinite(values[key]) or values[key] < 0.0:
                raise SimParamError("parameter '%s' must be finite and >= 0" % w)
    return values


def imperfections_from_scenario(scenario_dict):
    """The ``imperfections`` block of a scenario dict (raw YAML); disabled when absent."""
    block = (scenario_dict or {}).get("imperfections")
    if block is None:
        return Imperfections()
    values = _dataclass_from(Imperfections, {k: v for k, v in block.items() if k != "spreads"}, "imperfections")
    spreads = Spreads(**_dataclass_from(Spreads, block.get("spreads") or {}, "imperfections.spreads"))
    if any(s < 0.0 for s in spreads.distortion_std):
        raise SimParamError("parameter 'imperfections.spreads.distortion_std' must be >= 0")
    out = Imperfections(spreads=spreads, **values)
    if out.camera_info not in ("robot_yaml", "true"):
        raise SimParamError("parameter 'imperfections.camera_info' must be 'robot_yaml' or 'true'")
    return out


def _rng(imp, kind, item_id):
    return np.random.default_rng(np.random.SeedSequence([int(imp.seed), KINDS[kind], int(item_id)]))


def draw_robot(imp, robot_id, hardware):
    """The true robot ``robot_id`` of nominal ``hardware`` (config.RobotHardware); the nominal robot
    itself when the block is disabled."""
    if not imp.enabled:
        return RobotTruth(robot_id, hardware)
    s = imp.spreads
    rng = _rng(imp, "camera", robot_id)
    cam = hardware.camera
    fx, fy = (f * (1.0 + rng.normal(0.0, s.focal_std_frac)) for f in (cam.fx_px, cam.fy_px))
    cx, cy = (c + rng.normal(0.0, s.principal_point_std_px) for c in (cam.cx_px, cam.cy_px))
    dist = tuple(float(m + rng.normal(0.0, d)) for m, d in zip(s.distortion_mean, s.distortion_std))
    rng = _rng(imp, "mount", robot_id)
    mount = tuple(float(v) for v in np.asarray(cam.mount_xyz_m) + rng.normal(0.0, s.mount_xyz_std_m, 3))
    mount_rpy = tuple(float(v) for v in rng.normal(0.0, s.mount_rpy_std_rad, 3))
    rng = _rng(imp, "markers", robot_id)
    offsets = tuple((mid, tuple(float(v) for v in np.concatenate([rng.normal(0.0, s.marker_xyz_std_m, 3),
                                                                    rng.normal(0.0, s.marker_rpy_std_rad, 3)])))
                    for mid in device.marker_id_range(robot_id, hardware.ids_per_robot)[:device.HEXAGON_FACES
                                                                                         + device.CUBE_FACES])
    rng = _rng(imp, "drive", robot_id)
    radius = tuple(float(v) for v in rng.normal(0.0, s.wheel_radius_std_frac, 2))
    separation = float(rng.normal(0.0, s.wheel_separation_std_frac))
    servo_zero = float(_rng(imp, "servo", robot_id).normal(0.0, s.servo_zero_std_rad))
    camera = dataclasses.replace(cam, fx_px=float(fx), fy_px=float(fy), cx_px=float(cx), cy_px=float(cy),
                                 distortion=dist, mount_xyz_m=mount, mount_rpy_rad=mount_rpy)
    true_hw = dataclasses.replace(hardware, camera=camera, marker_offsets=offsets)
    return RobotTruth(robot_id, true_hw, radius, separation, servo_zero)


def true_scenario(imp, scenario):
    """The scenario with each landmark where it really hangs (config.Scenario); itself when disabled."""
    if not imp.enabled:
        return scenario
    s = imp.spreads
    items = []
    for lm in scenario.landmarks.items:
        rng = _rng(imp, "landmark", lm.id)
        dx, dy, dz = rng.normal(0.0, s.landmark_xyz_std_m, 3)
        dyaw = rng.normal(0.0, s.landmark_yaw_std_rad)
        items.append(dataclasses.replace(lm, x=lm.x + float(dx), y=lm.y + float(dy), z=lm.z + float(dz),
                                         normal_yaw=lm.normal_yaw + float(dyaw)))
    return dataclasses.replace(scenario, landmarks=dataclasses.replace(scenario.landmarks, items=tuple(items)))


def true_drive_params(drive_params, truth):
    """sim.yaml's DriveParams with this robot's drawn wheel errors added."""
    left, right = drive_params.wheel_radius_error
    return dataclasses.replace(drive_params,
                               wheel_radius_error=(left + truth.wheel_radius_error[0],
                                                   right + truth.wheel_radius_error[1]),
                               wheel_separation_error=drive_params.wheel_separation_error
                               + truth.wheel_separation_error)


def motion_blur(image, yaw_rate_rad_s, fx_px, exposure_s):
    """Horizontal box blur of |yaw rate| fx exposure px (a camera turning about the vertical axis
    smears the scene sideways during its exposure); the image itself below one pixel of smear."""
    length = abs(yaw_rate_rad_s) * fx_px * exposure_s
    if exposure_s <= 0.0 or length < 1.0:
        return image
    import cv2
    n = int(math.ceil(length)) | 1                      # odd kernel, centred on the mid-exposure pose
    kernel = np.zeros((1, n), dtype=np.float32)
    kernel[0, :] = 1.0 / n
    return cv2.filter2D(image, -1, kernel, borderType=cv2.BORDER_REPLICATE)


def describe_truth(truth):
    """One log line of a robot's drawn errors (for the simulator's start-up log)."""
    cam = truth.hardware.camera
    return ("fx %.2f fy %.2f cx %.2f cy %.2f D %s mount %s m rpy %s rad, wheel radius errors %s, "
            "separation error %.4f, servo zero %.4f rad" % (
                cam.fx_px, cam.fy_px, cam.cx_px, cam.cy_px, [round(v, 4) for v in cam.distortion],
                [round(v, 4) for v in cam.mount_xyz_m], [round(v, 4) for v in cam.mount_rpy_rad],
                [round(v, 4) for v in truth.wheel_radius_error], truth.wheel_separation_error,
                truth.servo_zero_rad))
