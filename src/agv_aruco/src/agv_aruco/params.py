"""Parameters of agv_aruco (``config/aruco.yaml``) as their schema, no ROS.

Each key is declared with its unit and range in the dataclasses below (agv_common.schema); a key
declared without a default is required (config/aruco.yaml supplies it: one sigma-model class serves
three sections with different values), the few optional ones carry their default.
``params_from_dict`` takes the node's private parameters (or the parsed YAML) and raises ``ParamError``
(agv_common's) naming the key on an unknown (with the nearest declared name), missing or invalid value;
only the checks relating two values are written here.
"""
import math
import os
from dataclasses import dataclass
from typing import Tuple

import yaml

from agv_common import schema
from agv_common.schema import choice, flag, integer, names, ranged, text

METHODS = ("paper", "rigid")
INF = math.inf


ParamError = schema.ParamError     # agv_common's one error class (a bad parameter; the message names the key)


def _pos(unit, doc, **kw):
    return ranged(unit, 0.0, INF, doc, min_open=True, **kw)


def _nonneg(unit, doc, **kw):
    return ranged(unit, 0.0, INF, doc, **kw)


@dataclass(frozen=True)
class DetectorParams:
    corner_refine_win_size_px: int = integer("px", 1, 50, "half window of the sub-pixel corner refinement")
    corner_refine_max_iterations: int = integer("1", 1, 1000, "iterations of the sub-pixel refinement")
    corner_refine_min_accuracy_px: float = _pos("px", "the refinement stops when a corner moves less")
    min_marker_perimeter_rate: float = ranged("1", 0.0, 4.0, "smallest marker perimeter / the image's larger side",
                                              min_open=True)
    edge_refine_passes: int = integer("1", 0, 10, "passes of agv_aruco.refine (border edge lines); 0: OpenCV's")
    edge_refine_side_fraction: Tuple[float, float] = ranged("1", 0.0, 1.0, "part of each side sampled (start < end)",
                                                            components=("start", "end"))
    edge_refine_points_per_side: int = integer("1", 3, 100, "intensity profiles across each side per pass")
    edge_refine_min_contrast_gray: float = _nonneg("gray", "a profile with less max - min is not used")
    edge_refine_profile_modules: Tuple[float, float] = ranged(
        "modules", -10.0, 10.0, "profile across a side, from inside (< 0) to outside (> 0) the side line",
        components=("start", "end"))
    edge_refine_profile_samples: int = integer("1", 3, 101, "samples per profile")
    pattern_refine_max_side_px: float = _nonneg("px", "device markers up to this side: agv_aruco.pattern (0: off)")
    pattern_refine_passes: int = integer("1", 1, 20, "agv_aruco.pattern: linear homography updates", default=2)
    pattern_refine_profile_samples: int = integer("1", 3, 101, "agv_aruco.pattern: samples across each module edge",
                                                  default=9)
    pattern_refine_profile_span_modules: float = ranged("modules", 0.0, 1.0, "agv_aruco.pattern: half length of "
                                                        "each edge profile", min_open=True, default=0.5)
    pattern_refine_max_move_modules: float = _pos("modules", "agv_aruco.pattern: a fit ending farther from its "
                                                  "coarse outline is not converged (corners kept)", default=1.0)
    bit_margin_per_cell: float = ranged("cells", 0.0, 0.49, "part of each bit cell left out at each side when OpenCV "
                                        "reads the bits (perspectiveRemoveIgnoredMarginPerCell)", default=0.13)
    bit_pixels_per_cell: int = integer("px", 2, 32, "side of a bit cell in OpenCV's warped marker "
                                       "(perspectiveRemovePixelPerCell)", default=4)
    error_correction_rate: float = ranged("1", 0.0, 1.0, "bits corrected / the dictionary's correction capacity "
                                          "(OpenCV's errorCorrectionRate)", default=0.6)

    @property
    def edge_refine_profile(self):
        """(start modules, end modules, samples) of each intensity profile (agv_aruco.refine)."""
        return self.edge_refine_profile_modules + (self.edge_refine_profile_samples,)


@dataclass(frozen=True)
class LandmarkParams:
    use_marker_corners: bool = flag("solvePnP also on the diamond's 16 marker corners")
    inner_corner_win_px: int = integer("px", 0, 50, "cornerSubPix half window on the inner corners (0: prediction)")
    inner_corner_iterations: int = integer("1", 1, 1000, "cornerSubPix iterations")
    inner_corner_eps_px: float = _pos("px", "cornerSubPix stops when a corner moves less")
    duplicate_solution_rad: float = _pos("rad", "pose candidates closer than this are one")
    planar_refine: bool = flag("refine (x, y, theta) with the camera's known height and tilt")
    max_ambiguous_heading_gap_rad: float = _pos("rad", "ambiguous branches further apart: the diamond is dropped")


@dataclass(frozen=True)
class SigmaModel:
    """sigma = gain * distance * s + floor (position), gain * s + floor (heading); SPEC Secs. 4, 6."""
    depth_gain: float = _nonneg("1", "position sigma along the camera ray per distance x s")
    lateral_gain: float = _nonneg("1", "position sigma across the ray per distance x s")
    heading_gain: float = _nonneg("rad", "heading sigma per s")
    position_floor_m: float = _pos("m", "added to every position sigma")
    heading_floor_rad: float = _pos("rad", "added to the heading sigma")
    inflation: float = ranged("1", 1.0, 100.0, "every sigma of the model x this (measured on unseen conditions)")
    information_gain: float = _nonneg("1", "> 0 (rigid planar fit only): cov = (gain sigma_px)^2 inv(J'J) instead",
                                      default=0.0)
    information_floor_px: float = _nonneg("px", "sigma_px = max(RMS, this) of the information model", default=0.0)


@dataclass(frozen=True)
class CovarianceParams:
    pixel_noise_floor_px: float = _pos("px", "floor of sigma_px")
    device_paper: SigmaModel
    device_rigid: SigmaModel
    landmark: SigmaModel
    max_sigma_m: float = _pos("m", "cap of a position sigma")
    max_sigma_rad: float = _pos("rad", "cap of a heading sigma")


@dataclass(frozen=True)
class TimingParams:
    angle_history_s: float = _pos("s", "platform/joint_states history kept to interpolate to the image stamp")
    angle_max_gap_s: float = _pos("s", "an image further from any angle sample is skipped, counted")
    odom_max_age_s: float = _pos("s", "older ekf/odom: the `global` fields are not filled")
    log_throttle_s: float = _pos("s", "minimum time between two log lines of one kind")
    stats_period_s: float = _pos("s", "period of the info line with the counters")
    angle_latency_s: float = _nonneg("s", "time std of an unstamped angle sample (stamped on arrival)")
    angle_rate_window_s: float = _pos("s", "the platform rate is the larger |mean rate| over this before/after")
    angle_stamp_sigma_s: float = _nonneg("s", "time std of a stamped angle sample (rosserial's time sync)")

    def angle_time_sigma_s(self, unstamped):
        """Std (s) of the time of a platform angle sample: ``angle_latency_s`` for samples stamped on
        arrival (the fallback), ``angle_stamp_sigma_s`` for stamped ones (rosserial's time sync)."""
        return self.angle_latency_s if unstamped else self.angle_stamp_sigma_s


ROI_CROPS = ("separate", "union")


@dataclass(frozen=True)
class RoiParams:
    """Region-of-interest detection (agv_aruco.roi): crops around the previous frame's markers."""
    enabled: bool = flag("detect in crops around the previous frame's markers (false: every frame whole)")
    full_scan_every: int = integer("frames", 1, 1000, "a full-frame scan at least every this many frames (1: always)")
    margin_px: float = ranged("px", 12.0, 1000.0, "fixed margin of each crop around its marker's box, each side "
                              "(>= 12: OpenCV's adaptive threshold window)")
    margin_side_fraction: float = _nonneg("1", "margin added per px of the marker's side (robots' relative motion)")
    margin_motion_fraction: float = _nonneg("1", "margin added per px of the predicted shift of the camera's yaw")
    entry_strip_px: float = _nonneg("px", "while the camera yaws: a strip this wide plus the shift along the image "
                                    "side it turns away from is searched too (0: off)")
    max_gap_s: float = _pos("s", "more time than this since the last frame (both stamped): full-frame scan")
    memory_frames: int = integer("frames", 0, 100, "a marker lost this many frames ago or fewer keeps its crop "
                                 "(not expected in it)")
    lost_scan_same_frame: bool = flag("a crop lost an expected marker: the same frame is scanned whole again "
                                      "(false: the next frame is)")
    crops: str = choice(ROI_CROPS, "separate: one crop per marker, overlapping ones merged; union: one box")


@dataclass(frozen=True)
class ArucoParams:
    """config/aruco.yaml as its schema (meanings in its comments)."""
    dictionary: str = text("OpenCV ArUco dictionary of every marker")
    method: str = choice(METHODS, "paper: per-marker centres (Eqs. 8-18); rigid: one fit over a device's faces")
    detector: DetectorParams
    min_marker_area_px: float = _nonneg("px^2", "a smaller marker (Eq. 13 area) is ignored and counted")
    max_reprojection_error_px: float = _pos("px", "a marker or diamond pose with a larger RMS error is rejected")
    ambiguity_ratio: float = ranged("1", 0.0, 1.0, "IPPE: ambiguous when best / second error > this",
                                    min_open=True)
    sqpnp_above_rms_px: float = _nonneg("px", "SQPnP backs up IPPE_SQUARE above this RMS (0: always)")
    ambiguous_heading: bool = flag("an ambiguous hexagon marker may set the heading when another face does")
    rigid_planar_fit: bool = flag("method rigid: fit (x, y, theta) after the 6-DOF solvePnP")
    planar_fit_iterations: int = integer("1", 1, 100, "Gauss-Newton steps of the planar fits")
    planar_fit_tolerance: float = _pos("m, rad", "the fits stop on a smaller step")
    landmark: LandmarkParams
    covariance: CovarianceParams
    timing: TimingParams
    roi: RoiParams
    rigid_yaw_seeds: int = integer("1", 0, 72, "method rigid: heading starts of the planar fit (0: none)")
    ambiguous_below_px: float = _nonneg("px", "method paper: the other IPPE branch within this RMS: ambiguous")
    opencv_threads: int = integer("1", 0, 64, "cv2.setNumThreads of aruco_node (0: OpenCV's default)", default=1)
    joint_states_publishers: Tuple[str, ...] = names("caller ids allowed on platform/joint_states ([]: any)",
                                                     default=())


def params_from_dict(d):
    """Validate the private parameters of ``aruco_node`` (the keys of config/aruco.yaml)."""
    p = schema.read(ArucoParams, d)
    det = p.detector
    lo, hi = det.edge_refine_side_fraction
    if not lo < hi:
        raise ParamError("parameter '~detector.edge_refine_side_fraction' must have start < end, got %r"
                         % (list(det.edge_refine_side_fraction),))
    lo, hi = det.edge_refine_profile_modules
    if not lo < 0.0 < hi:
        raise ParamError("parameter '~detector.edge_refine_profile_modules' must have start < 0 < end, got %r"
                         % (list(det.edge_refine_profile_modules),))
    return p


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
