"""One frame in, devices and landmark poses out (SPEC Secs. 3-6), no ROS.

``VisionPipeline.process`` detects every marker once (ArUco, sub-pixel corners; with ``roi.enabled`` in
crops around the previous frame's markers, agv_aruco.roi), sorts them into
other robots' devices, the landmark diamonds' markers, this robot's own markers and unknown IDs,
refines their corners on the border edges (agv_aruco.refine), then runs the per-device method
(``paper`` or ``rigid``) and identifies the map's diamonds from the landmark markers' ids.
"""
import collections
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import cv2
import numpy as np

from agv_common.device import R_PLATFORM_OPTICAL, device_faces, diamond_inner_corners_local, robot_of_marker
from agv_common.textures import dictionary as aruco_dictionary
from agv_common.transforms import compose2d

from agv_aruco.devices import estimate_paper, estimate_rigid, observe_face
from agv_aruco.landmarks import AMBIGUOUS, diamond_marker_corners_local, estimate_landmark
from agv_aruco.markers import all_finite, marker_pose, shoelace_areas
from agv_aruco.pattern import marker_bits, refine_patterns
from agv_aruco.refine import refine_array
from agv_aruco.roi import FALLBACK, FULL, ROI, RoiTracker, detect_in_crops, subpix_corners

# Numerical failures of one detection (degenerate or NaN corners reaching OpenCV / numpy): that
# detection is dropped and counted, the frame goes on.
NUMERICAL_ERRORS = (cv2.error, np.linalg.LinAlgError, ValueError, ZeroDivisionError, FloatingPointError)

# The world's up in the optical frame of the level camera (y points down; agv_common.device).
UP_CAMERA = R_PLATFORM_OPTICAL.T @ np.array([0.0, 0.0, 1.0])


@dataclass
class FrameResult:
    """What one image gave: device estimates, landmark estimates, and the raw detections."""
    devices: list = field(default_factory=list)
    landmarks: list = field(default_factory=list)
    marker_corners: List[np.ndarray] = field(default_factory=list)
    marker_ids: List[int] = field(default_factory=list)
    rejections: Dict[str, int] = field(default_factory=dict)
    scan: str = FULL        # how the markers were found: full frame, crops (roi), crops then full (fallback)


def make_detector(params, subpix=True):
    """cv2.aruco.ArucoDetector with the detector.* parameters, CORNER_REFINE_SUBPIX when ``subpix``
    (else CORNER_REFINE_NONE: the pipeline refines the corners itself, agv_aruco.roi.subpix_corners)."""
    return cv2.aruco.ArucoDetector(aruco_dictionary(params.dictionary), detector_parameters(params, subpix))


def detector_parameters(params, subpix=True):
    """cv2.aruco.DetectorParameters of the detector.* parameters (``make_detector``)."""
    det = cv2.aruco.DetectorParameters()
    set_bit_reading(det, params.detector)
    det.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX if subpix else cv2.aruco.CORNER_REFINE_NONE
    det.cornerRefinementWinSize = params.detector.corner_refine_win_size_px
    det.cornerRefinementMaxIterations = params.detector.corner_refine_max_iterations
    det.cornerRefinementMinAccuracy = params.detector.corner_refine_min_accuracy_px
    det.minMarkerPerimeterRate = params.detector.min_marker_perimeter_rate
    return det


def set_bit_reading(det, detector):
    """How OpenCV reads a candidate's bits (detector.bit_*, error_correction_rate) into the
    cv2.aruco.DetectorParameters ``det``. The bits are read from the candidate warped to
    ``bit_pixels_per_cell`` px per cell, each cell without ``int(bit_margin_per_cell x that)`` px at
    each side: on 10-12 px markers (1.5-1.7 px per module, 2.5-3 m) OpenCV's default (0.13 x 4 = 0
    px) mixes the neighbouring cells into each bit (README "At range")."""
    det.perspectiveRemoveIgnoredMarginPerCell = detector.bit_margin_per_cell
    det.perspectiveRemovePixelPerCell = detector.bit_pixels_per_cell
    det.errorCorrectionRate = detector.error_correction_rate


class VisionPipeline:
    """Detector state for one observing robot ``robot_id`` (its own markers are ignored); the devices
    of the scenario's robots are detected (of ``robot_ids`` instead, when given). ``scenario`` None:
    no landmarks (devices only, ``robot_ids`` needed)."""

    def __init__(self, params, robot_id, hardware, scenario, robot_ids=None):
        self.params = params
        self.robot_id = int(robot_id)
        self.hardware = hardware
        if scenario is None and robot_ids is None:
            raise ValueError("VisionPipeline without a scenario needs robot_ids")
        self.landmarks = scenario.landmarks if scenario is not None else None
        # OpenCV's sub-pixel step stays on before the edge-line refinement (starting that from
        # CORNER_REFINE_NONE corners saved ~0.3 ms but made the paper heading's covariance over-confident);
        # it runs here on the full image (roi.subpix_corners, OpenCV's own rule), so that markers found in
        # a crop get the full frame's corners.
        self.det_params = detector_parameters(params, subpix=False)
        self.subpix_params = detector_parameters(params, subpix=True)
        self.detector = cv2.aruco.ArucoDetector(aruco_dictionary(params.dictionary), self.det_params)
        self.crop_params = detector_parameters(params, subpix=False)
        self.crop_detector = cv2.aruco.ArucoDetector(aruco_dictionary(params.dictionary), self.crop_params)
        self.bare_detector = make_detector(params)     # the speed floor: OpenCV's sub-pixel corners, nothing after
        self.modules = aruco_dictionary(params.dictionary).markerSize + 2
        self.roi = RoiTracker(params.roi)
        self.last_crops = None
        self.scans = collections.Counter()             # frames by how their markers were found (FULL, ROI, FALLBACK)
        self._dlt_cache = {}
        self.faces = {}
        for rid in (robot_ids if robot_ids is not None else [spec.id for spec in scenario.robots]):
            for face in device_faces(int(rid), hardware):
                self.faces[face.marker_id] = face
        self.landmark_marker_ids = {m for lm in (self.landmarks.items if self.landmarks else ()) for m in lm.marker_ids}
        self.counters = collections.Counter()

    def detect(self, gray, K=None, theta_p_rad=None, ekf_pose=None, stamp_s=None):
        """The pipeline's marker detection: (list of (4, 2) corners, list of ids, scan). With ``roi.enabled``
        and ``K`` in crops predicted from the previous call's markers (agv_aruco.roi), with the camera's yaw
        change from ``theta_p_rad`` and ``ekf_pose``'s heading; else, and when a crop lost a marker, the
        full frame. The corners are OpenCV's sub-pixel ones on the full image either way."""
        crops, expected = (None, set()) if K is None else self.roi.plan(gray.shape, K, theta_p_rad, ekf_pose,
                                                                         stamp_s)
        scan = FULL
        self.last_crops = crops                     # (x0, y0, x1, y1) px searched last, None: the full frame
        if crops is not None:
            corners, ids = detect_in_crops(self.crop_detector, self.crop_params, gray, crops)
            scan = ROI
            if not expected <= set(ids):
                if self.params.roi.lost_scan_same_frame:
                    scan = FALLBACK
                else:
                    self.roi.full_next = True        # the next frame is scanned whole
                    self.scans["lost"] += 1
        if scan != ROI:
            lost = expected - set(ids) if crops is not None else set()
            corners, ids = self._detect_with(self.detector, gray)
            if lost & set(ids):
                self.scans["fallback_recovered"] += 1      # the full scan found a marker the crops had lost
        corners = subpix_corners(gray, corners, self.subpix_params, self.modules)
        self.roi.update(gray.shape, corners, ids, theta_p_rad, ekf_pose, stamp_s, full=scan != ROI, K=K)
        self.scans[scan] += 1
        return corners, ids, scan

    def detect_bare(self, gray):
        """Bare OpenCV marker detection with CORNER_REFINE_SUBPIX (the speed floor of the bench)."""
        return self._detect_with(self.bare_detector, gray)

    @staticmethod
    def _detect_with(detector, gray):
        corners, ids, _ = detector.detectMarkers(gray)
        if ids is None:
            return [], []
        return [np.asarray(c, dtype=float).reshape(4, 2) for c in corners], [int(i) for i in ids.reshape(-1)]

    def marker_corners(self, gray):
        """The markers of one image with the pipeline's corners (OpenCV's sub-pixel corners, then the
        edge-line and pattern refinement), before any pose: ({robot id: [(marker id, corners (4, 2))]}
        of the other robots' device markers, {marker id: corners} of the landmarks' markers), the
        same filters as ``process`` (own, unknown, too small markers dropped; not counted). For the
        calibration tools, which fit their models to the corners the detector will see. The whole
        image is scanned (no region of interest: the views need not follow each other)."""
        corners, ids, _ = self.detect(gray)
        device_markers, landmark_markers = self._sort(corners, ids, collections.Counter())
        self._refine(gray, device_markers, landmark_markers)
        return dict(device_markers), landmark_markers

    def process(self, gray, K, D, theta_p_rad, ekf_pose=None, method=None, theta_p_sigma_rad=0.0, stamp_s=None):
        """Run the whole pipeline on one grey image. ``ekf_pose`` (x, y, theta) in map or None;
        ``theta_p_sigma_rad``: uncertainty of ``theta_p_rad`` (platform turning), widens the landmark fixes;
        ``stamp_s``: the image's time (s) or None (the region-of-interest detection's ``roi.max_gap_s``)."""
        result = FrameResult()
        counts = collections.Counter()
        corners, ids, result.scan = self.detect(gray, K, theta_p_rad, ekf_pose, stamp_s)
        result.marker_corners, result.marker_ids = corners, ids
        device_markers, landmark_markers = self._sort(corners, ids, counts)
        self._refine(gray, device_markers, landmark_markers)
        for robot_id, items in sorted(device_markers.items()):
            try:
                estimate = self._device(robot_id, items, K, D, theta_p_rad, method or self.params.method, counts)
            except NUMERICAL_ERRORS:
                counts["numerical_error"] += 1
                continue
            if estimate is not None and not estimate_is_finite(estimate.relative, estimate.covariance):
                counts["non_finite_device"] += 1
                continue
            if estimate is not None:
                if ekf_pose is not None:
                    estimate.global_pose = compose2d(ekf_pose, estimate.relative)
                result.devices.append(estimate)
        if landmark_markers:
            try:
                result.landmarks = self._landmarks(gray, landmark_markers, K, D, theta_p_rad, counts,
                                                   theta_p_sigma_rad)
            except NUMERICAL_ERRORS:
                counts["numerical_error"] += 1
        self.counters.update(counts)
        result.rejections = dict(counts)
        return result

    def _sort(self, corners, ids, counts):
        devices = collections.defaultdict(list)
        landmarks = {}
        if not corners:
            return devices, landmarks
        stacked = np.asarray(corners, dtype=float).reshape(-1, 4, 2)
        finite = np.isfinite(stacked).all(axis=(1, 2)).tolist()
        with np.errstate(invalid="ignore"):
            small = (shoelace_areas(stacked) < self.params.min_marker_area_px).tolist()  # also degenerate corners
        for c, marker_id, ok, too_small in zip(corners, ids, finite, small):
            if not ok:
                counts["bad_corners"] += 1
                continue
            if marker_id in self.landmark_marker_ids:
                if too_small:
                    counts["small_marker"] += 1
                else:
                    landmarks[marker_id] = c
                continue
            owner = robot_of_marker(marker_id, self.hardware.ids_per_robot)
            if marker_id not in self.faces or owner is None:
                counts["unknown_marker"] += 1
            elif owner[0] == self.robot_id:
                counts["own_marker"] += 1
            elif too_small:
                counts["small_marker"] += 1
            else:
                devices[owner[0]].append((marker_id, c))
        return devices, landmarks

    def _refine(self, gray, device_markers, landmark_markers):
        """Small device markers: the pattern fit (agv_aruco.pattern); every other kept marker, and those
        whose pattern fit failed: the edge-line refinement (agv_aruco.refine), in one batch (its markers are
        independent of each other, so leaving out the pattern-fitted ones changes no corner)."""
        if self.params.detector.edge_refine_passes <= 0:
            return
        keys = [(rid, i) for rid, items in device_markers.items() for i in range(len(items))]
        ids = list(landmark_markers)
        corners = [device_markers[rid][i][1] for rid, i in keys] + [landmark_markers[m] for m in ids]
        if not corners:
            return
        det = self.params.detector
        corners = np.asarray(corners, dtype=float)
        small = det.pattern_refine_max_side_px ** 2
        fit = {}
        if small > 0.0 and keys:
            raw = corners[:len(keys)]
            with np.errstate(invalid="ignore"):
                chosen = np.flatnonzero(shoelace_areas(raw) <= small)
            if len(chosen):
                # small device markers: the model fit on their bit patterns, from OpenCV's corners
                bits = [marker_bits(self.params.dictionary, device_markers[keys[j][0]][keys[j][1]][0], self.modules)
                        for j in chosen]
                try:
                    fitted, fitted_ok = refine_patterns(gray, raw[chosen], bits, passes=det.pattern_refine_passes,
                                                        samples=det.pattern_refine_profile_samples,
                                                        span=det.pattern_refine_profile_span_modules,
                                                        max_move_modules=det.pattern_refine_max_move_modules)
                except NUMERICAL_ERRORS:       # keep the edge-line corners of this frame's markers
                    fitted, fitted_ok = raw[chosen], np.zeros(len(chosen), dtype=bool)
                self.counters["pattern_refine_failed"] += int((~fitted_ok).sum())
                fit = {int(j): c for j, c, good in zip(chosen, fitted, fitted_ok) if good}
        rest = [j for j in range(len(corners)) if j not in fit]
        refined = {}
        if rest:
            out = refine_array(gray, corners[rest], self.modules, det.edge_refine_passes,
                               det.edge_refine_side_fraction, det.edge_refine_points_per_side,
                               det.edge_refine_min_contrast_gray, det.edge_refine_profile)
            finite = np.isfinite(out).all(axis=(1, 2)).tolist()   # refine_pass keeps a failed marker's corners
            refined = {j: c for j, c, ok in zip(rest, out, finite) if ok}
        refined.update(fit)
        for j, (rid, i) in enumerate(keys):
            if j in refined:
                device_markers[rid][i] = (device_markers[rid][i][0], refined[j])
        for j, m in enumerate(ids, start=len(keys)):
            if j in refined:
                landmark_markers[m] = refined[j]

    def _device(self, robot_id, items, K, D, theta_p_rad, method, counts):
        observations = []
        for marker_id, c in items:
            face = self.faces[marker_id]
            pose = marker_pose(marker_id, c, face.marker_size_m, K, D, self.params.ambiguity_ratio, UP_CAMERA,
                               self.params.sqpnp_above_rms_px)
            if pose is None or not pose.reprojection_error_px <= self.params.max_reprojection_error_px:
                counts["bad_marker_pose"] += 1
                continue
            if pose.ambiguous:
                counts["ambiguous_marker"] += 1
            observations.append(observe_face(pose, face))
        if not observations:
            return None
        if method == "rigid":
            return estimate_rigid(robot_id, observations, theta_p_rad, self.hardware, K, D, self.params)
        return estimate_paper(robot_id, observations, theta_p_rad, self.hardware, self.params)

    def _landmarks(self, gray, markers, K, D, theta_p_rad, counts, theta_p_sigma_rad=0.0):
        """Landmark fixes from the map's diamonds whose 4 markers were all detected. The diamond is
        identified by its marker ids (no second detection: cv2 detectDiamonds cost as much as a
        whole fix); the 4 markers must sit where the map's diamond has them, else ``unknown_diamond``."""
        estimates = []
        for landmark in self.landmarks.items:
            if not all(m in markers for m in landmark.marker_ids):
                continue
            try:
                inner = self._inner_corners(gray, landmark, markers)
                est = None if inner is None else estimate_landmark(
                    landmark, self.landmarks, inner, markers, theta_p_rad, self.hardware, K, D, self.params,
                    theta_p_sigma_rad)
            except NUMERICAL_ERRORS:
                counts["numerical_error"] += 1
                continue
            if inner is None:
                counts["unknown_diamond"] += 1
                continue
            if est is AMBIGUOUS:
                counts["ambiguous_diamond"] += 1
                continue
            if est is not None and not estimate_is_finite(est.robot_pose, est.covariance):
                counts["non_finite_landmark"] += 1
                continue
            if est is None or not est.reprojection_error_px <= self.params.max_reprojection_error_px:
                counts["bad_diamond_pose"] += 1
                continue
            estimates.append(est)
        return estimates

    def _inner_corners(self, gray, landmark, markers):
        """The diamond's 4 inner chessboard corners (4, 2) px, TL, TR, BR, BL, or None when its
        markers do not form the map's diamond.

        The homography of the diamond plane fitted to the 16 (edge-refined) marker corners predicts
        them; its RMS residual above ``max_reprojection_error_px`` means the 4 markers are not
        arranged as in the map. With ``landmark.inner_corner_win_px`` > 0 the prediction is then
        refined by cv2.cornerSubPix on the chessboard saddle (it also absorbs lens distortion,
        which a pixel-space homography ignores)."""
        lm = self.params.landmark
        img = np.vstack([markers[m] for m in landmark.marker_ids])
        pred = self._homography_points(landmark, img)
        if pred is None:
            return None
        residual = pred[:16] - img
        if not math.sqrt(float((residual * residual).sum()) / 16.0) <= self.params.max_reprojection_error_px:
            return None
        if lm.inner_corner_win_px <= 0:
            return pred[16:]
        pts = pred[16:].astype(np.float32).reshape(-1, 1, 2)
        criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, lm.inner_corner_iterations, lm.inner_corner_eps_px)
        win = (lm.inner_corner_win_px, lm.inner_corner_win_px)
        return cv2.cornerSubPix(gray, pts, win, (-1, -1), criteria).reshape(4, 2).astype(float)

    def _homography_points(self, landmark, img):
        """The 16 marker corners and then the 4 inner corners (20, 2) px mapped by the homography
        fitted to the 16 detected marker corners ``img`` (16, 2), None if degenerate.

        Linear least squares with h33 = 1 (one cv2.solve, QR; cv2.findHomography's LM refinement
        cost 4x as much for a start point that cornerSubPix refines anyway); the diamond coordinates
        are in square lengths so that the columns are of similar size."""
        A0, points = self._diamond_dlt(landmark)
        A = A0.copy()
        xy = points[:16, :2]
        A[0::2, 6:] = -img[:, :1] * xy
        A[1::2, 6:] = -img[:, 1:] * xy
        ok, h = cv2.solve(A, img.reshape(32, 1), flags=cv2.DECOMP_QR)
        if not ok or not all_finite(h):
            return None
        proj = points @ np.append(h.ravel(), 1.0).reshape(3, 3).T
        return proj[:, :2] / proj[:, 2:]

    def _diamond_dlt(self, landmark):
        """Constant part (32, 8) of the homography's linear system and the homogeneous diamond
        points (20, 3) (16 marker corners in ``marker_ids`` order, then the 4 inner corners), in
        square lengths; cached per landmark."""
        cached = self._dlt_cache.get(landmark.marker_ids)
        if cached is None:
            scale = 1.0 / self.landmarks.square_length_m
            local = diamond_marker_corners_local(self.landmarks, landmark.marker_ids)[:, :, :2].reshape(16, 2)
            xy = np.vstack([local, diamond_inner_corners_local(self.landmarks)[:, :2]]) * scale
            points = np.column_stack([xy, np.ones(20)])
            A0 = np.zeros((32, 8))
            A0[0::2, 0:3] = points[:16]
            A0[1::2, 3:6] = points[:16]
            cached = self._dlt_cache[landmark.marker_ids] = (A0, points)
        return cached


def estimate_is_finite(pose, covariance):
    """True when a pose (x, y, theta) and its 3x3 covariance are all finite."""
    return math.isfinite(sum(float(v) for v in pose)) and all_finite(covariance)


def estimate_for(result, robot_id) -> Optional[object]:
    """The DeviceEstimate of ``robot_id`` in a FrameResult, or None."""
    for est in result.devices:
        if est.robot_id == robot_id:
            return est
    return None
