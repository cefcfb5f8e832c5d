"""Parameters of agv_aruco (``config/aruco.yaml``) as a validated dataclass, no ROS.

``params_from_dict`` takes the node's private parameters (or the parsed YAML) and raises
``ParamError`` naming the key when a value is missing or out of range.
"""
import math
import os
from dataclasses import dataclass
from typing import Tuple

import yaml

from agv_common import schema

METHODS = ("paper", "rigid")


ParamError = schema.ParamError     # agv_common's one error class (a bad parameter; the message names the key)


@dataclass(frozen=True)
class DetectorParams:
    corner_refine_win_size_px: int
    corner_refine_max_iterations: int
    corner_refine_min_accuracy_px: float
    min_marker_perimeter_rate: float
    edge_refine_passes: int
    edge_refine_side_fraction: tuple
    edge_refine_points_per_side: int
    edge_refine_min_contrast_gray: float
    edge_refine_profile: tuple          # (start modules, end modules, samples)
    pattern_refine_max_side_px: float = 0.0   # device markers up to this side: agv_aruco.pattern (0: off)


@dataclass(frozen=True)
class LandmarkParams:
    use_marker_corners: bool
    inner_corner_win_px: int
    inner_corner_iterations: int
    inner_corner_eps_px: float
    duplicate_solution_rad: float
    planar_refine: bool
    max_ambiguous_heading_gap_rad: float


@dataclass(frozen=True)
class SigmaModel:
    """sigma = gain * distance * s + floor (position), gain * s + floor (heading); SPEC Secs. 4, 6."""
    depth_gain: float
    lateral_gain: float
    heading_gain: float
    position_floor_m: float
    heading_floor_rad: float
    inflation: float = 1.0      # every sigma of the model x this (measured on unseen conditions, README)
    information_gain: float = 0.0   # > 0 (rigid planar fit only): cov = (gain sigma_px)^2 inv(J'J) instead
    information_floor_px: float = 0.0   # sigma_px = max(RMS, this) of the information model


@dataclass(frozen=True)
class CovarianceParams:
    pixel_noise_floor_px: float
    device_paper: SigmaModel
    device_rigid: SigmaModel
    landmark: SigmaModel
    max_sigma_m: float
    max_sigma_rad: float


@dataclass(frozen=True)
class TimingParams:
    angle_history_s: float
    angle_max_gap_s: float
    odom_max_age_s: float
    log_throttle_s: float
    stats_period_s: float
    angle_latency_s: float
    angle_rate_window_s: float
    angle_stamp_sigma_s: float = 0.0

    def angle_time_sigma_s(self, unstamped):
        """Std (s) of the time of a platform angle sample: ``angle_latency_s`` for samples stamped on
        arrival (the fallback), ``angle_stamp_sigma_s`` for stamped ones (rosserial's time sync)."""
        return self.angle_latency_s if unstamped else self.angle_stamp_sigma_s


@dataclass(frozen=True)
class ArucoParams:
    dictionary: str
    method: str
    detector: DetectorParams
    min_marker_area_px: float
    max_reprojection_error_px: float
    ambiguity_ratio: float
    sqpnp_above_rms_px: float
    ambiguous_heading: bool
    rigid_planar_fit: bool
    planar_fit_iterations: int
    planar_fit_tolerance: float
    landmark: LandmarkParams
    covariance: CovarianceParams
    timing: TimingParams
    opencv_threads: int = 1     # cv2.setNumThreads of aruco_node (0: OpenCV's default)
    joint_states_publishers: Tuple[str, ...] = ()   # caller ids allowed on platform/joint_states (): any
    rigid_yaw_seeds: int = 12   # method rigid: heading starts of the planar fit over the circle (0: none)
    ambiguous_below_px: float = 0.0   # method paper: the heading face's other IPPE branch within this RMS: ambiguous


def _get(d, key, where):
    if not isinstance(d, dict) or key not in d:
        raise ParamError("missing parameter '%s%s'" % (where, key))
    return d[key]


def _number(d, key, where, low=None, high=None, low_open=False):
    value = _get(d, key, where)
    if isinstance(value, bool):
        raise ParamError("parameter '%s%s' must be a number, got %r" % (where, key, value))
    try:
        value = float(value)
    except (TypeError, ValueError) as err:
        raise ParamError("parameter '%s%s' must be a number, got %r" % (where, key, value)) from err
    bad_low = low is not None and (value <= low if low_open else value < low)
    if not math.isfinite(value) or bad_low or (high is not None and value > high):
        raise ParamError("parameter '%s%s' = %r is out of range [%s, %s]%s" % (
            where, key, value, low, high, " (lower bound excluded)" if low_open else ""))
    return value


def _positive(d, key, where):
    return _number(d, key, where, 0.0, None, low_open=True)


def _nonneg(d, key, where):
    return _number(d, key, where, 0.0)


def _flag(d, key, where):
    value = _get(d, key, where)
    if not isinstance(value, bool):
        raise ParamError("parameter '%s%s' must be true or false, got %r" % (where, key, value))
    return value


def _fraction_range(d, key, where):
    value = _get(d, key, where)
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ParamError("parameter '%s%s' must be [start, end], got %r" % (where, key, value))
    lo, hi = (_number({"v": v}, "v", where + key + ".", 0.0, 1.0) for v in value)
    if not lo < hi:
        raise ParamError("parameter '%s%s' must have start < end, got %r" % (where, key, value))
    return (lo, hi)


def _profile(d, key, samples_key, where):
    """(start, end, samples): a profile from ``start`` < 0 modules (inside the border) to ``end`` > 0
    modules (outside), in at least 3 samples."""
    value = _get(d, key, where)
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ParamError("parameter '%s%s' must be [start, end], got %r" % (where, key, value))
    lo, hi = (_number({"v": v}, "v", where + key + ".", -10.0, 10.0) for v in value)
    if not lo < 0.0 < hi:
        raise ParamError("parameter '%s%s' must have start < 0 < end, got %r" % (where, key, value))
    return (lo, hi, int(_number(d, samples_key, where, 3, 101)))


def _sigma_model(d, where):
    return SigmaModel(*(_nonneg(d, k, where) for k in ("depth_gain", "lateral_gain", "heading_gain")),
                      _positive(d, "position_floor_m", where), _positive(d, "heading_floor_rad", where),
                      _number(d, "inflation", where, 1.0, 100.0),
                      _nonneg(d, "information_gain", where) if "information_gain" in d else 0.0,
                      _nonneg(d, "information_floor_px", where) if "information_floor_px" in d else 0.0)


def _declared_keys():
    """The keys of config/aruco.yaml: the dataclass fields, with the edge profile as its two keys."""
    tree = schema.key_tree(ArucoParams)
    del tree["detector"]["edge_refine_profile"]
    tree["detector"].update(edge_refine_profile_modules=None, edge_refine_profile_samples=None)
    return tree


def params_from_dict(d):
    """Validate the private parameters of ``aruco_node`` (the keys of config/aruco.yaml)."""
    schema.reject_unknown(d, _declared_keys(), "~", ParamError)
    method = _get(d, "method", "")
    if method not in METHODS:
        raise ParamError("parameter 'method' must be one of %s, got %r" % (METHODS, method))
    det = _get(d, "detector", "")
    detector = DetectorParams(int(_number(det, "corner_refine_win_size_px", "detector.", 1, 50)),
                              int(_number(det, "corner_refine_max_iterations", "detector.", 1, 1000)),
                              _positive(det, "corner_refine_min_accuracy_px", "detector."),
                              _number(det, "min_marker_perimeter_rate", "detector.", 0.0, 4.0, low_open=True),
                              int(_number(det, "edge_refine_passes", "detector.", 0, 10)),
                              _fraction_range(det, "edge_refine_side_fraction", "detector."),
                              int(_number(det, "edge_refine_points_per_side", "detector.", 3, 100)),
                              _nonneg(det, "edge_refine_min_contrast_gray", "detector."),
                              _profile(det, "edge_refine_profile_modules", "edge_refine_profile_samples", "detector."),
                              _nonneg(det, "pattern_refine_max_side_px", "detector."))
    lm = _get(d, "landmark", "")
    landmark = LandmarkParams(_flag(lm, "use_marker_corners", "landmark."),
                              int(_number(lm, "inner_corner_win_px", "landmark.", 0, 50)),
                              int(_number(lm, "inner_corner_iterations", "landmark.", 1, 1000)),
                              _positive(lm, "inner_corner_eps_px", "landmark."),
                              _positive(lm, "duplicate_solution_rad", "landmark."),
                              _flag(lm, "planar_refine", "landmark."),
                              _positive(lm, "max_ambiguous_heading_gap_rad", "landmark."))
    cov = _get(d, "covariance", "")
    covariance = CovarianceParams(_positive(cov, "pixel_noise_floor_px", "covariance."),
                                  _sigma_model(_get(cov, "device_paper", "covariance."), "covariance.device_paper."),
                                  _sigma_model(_get(cov, "device_rigid", "covariance."), "covariance.device_rigid."),
                                  _sigma_model(_get(cov, "landmark", "covariance."), "covariance.landmark."),
                                  _positive(cov, "max_sigma_m", "covariance."),
                                  _positive(cov, "max_sigma_rad", "covariance."))
    tim = _get(d, "timing", "")
    timing = TimingParams(*(_positive(tim, k, "timing.") for k in
                            ("angle_history_s", "angle_max_gap_s", "odom_max_age_s", "log_throttle_s",
                             "stats_period_s")),
                          _nonneg(tim, "angle_latency_s", "timing."), _positive(tim, "angle_rate_window_s", "timing."),
                          _nonneg(tim, "angle_stamp_sigma_s", "timing."))
    dictionary = str(_get(d, "dictionary", ""))
    return ArucoParams(dictionary, method, detector, _nonneg(d, "min_marker_area_px", ""),
                       _positive(d, "max_reprojection_error_px", ""),
                       _number(d, "ambiguity_ratio", "", 0.0, 1.0, low_open=True),
                       _nonneg(d, "sqpnp_above_rms_px", ""),
                       _flag(d, "ambiguous_heading", ""), _flag(d, "rigid_planar_fit", ""),
                       int(_number(d, "planar_fit_iterations", "", 1, 100)), _positive(d, "planar_fit_tolerance", ""),
                       landmark, covariance, timing,
                       int(_number(d, "opencv_threads", "", 0, 64)) if "opencv_threads" in d else 1,
                       _names(d.get("joint_states_publishers", []), "joint_states_publishers"),
                       int(_number(d, "rigid_yaw_seeds", "", 0, 72)), _nonneg(d, "ambiguous_below_px", ""))


def _names(value, key):
    if not isinstance(value, (list, tuple)) or not all(isinstance(n, str) and n for n in value):
        raise ParamError("parameter '%s' must be a list of node names ([] = any), got %r" % (key, value))
    return tuple(value)


def default_params_path():
    """``config/aruco.yaml`` of this package: the source tree's, or the installed package's."""
    from agv_common.config import package_dir
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.join(package_dir("agv_aruco", os.path.normpath(os.path.join(here, "..", ".."))), "config",
                        "aruco.yaml")


def load_params(path=None):
    """Read and validate ``config/aruco.yaml`` (or ``path``)."""
    with open(path or default_params_path()) as stream:
        return params_from_dict(yaml.safe_load(stream))
