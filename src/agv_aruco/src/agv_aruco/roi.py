"""Region-of-interest marker detection (beyond the paper; issue 18): detect in crops around the markers
of the previous frame instead of the whole image, no ROS.

``RoiTracker`` keeps the image boxes of the markers the last frame found. For the next frame each box
is moved by the image shift the camera's own rotation since then predicts, and grown by a margin:

- the shift: the camera's yaw change dpsi (platform angle change plus, with an EKF pose on both
  frames, the robot's heading change; both wrapped) moves a point at column u by
  ``du = fx (1 + ((u - cx) / fx)^2) dpsi`` (pinhole, a yaw to the left moves the scene to the right);
- the margin (px, each side): ``roi.margin_px`` + ``roi.margin_side_fraction`` x the marker's side
  (relative motion of the robots moves near markers more pixels) + ``roi.margin_motion_fraction`` x
  |du| (the shift's error: tilt, the angle's timing).

When the camera yaws, a strip along the image side it turns away from (``roi.entry_strip_px`` plus the
predicted shift there, with its margin) is searched as well: markers entering the view. Boxes that
overlap are merged (``roi.crops: separate``), or all become one box (``union``). A full-frame
scan is done instead when there is no prior (first frame, nothing found last time, another image
size), every ``roi.full_scan_every`` frames, and when the stamps say more than ``roi.max_gap_s``
passed since the last frame. A crop detection that lost a marker one of the boxes expected (its predicted
box inside the image) is followed by a full scan: of the same frame (the fallback, ``roi.lost_scan_same_frame``:
a marker that moved out of its crop is still found in that frame) or of the next one.

A marker found in a crop is the full frame's: OpenCV runs without its corner refinement on the crop
(``minMarkerPerimeterRate`` scaled so that the smallest perimeter in pixels is the full frame's; the
adaptive threshold's windows, at most 23 px, need the margin >= 12 px), its integer contour corners are
offset back, and ``subpix_corners`` refines them on the full image exactly as OpenCV's
CORNER_REFINE_SUBPIX would (same window rule, same image), so the corners equal the full-frame ones.
"""
import math

import cv2
import numpy as np

from agv_common.angles import angle_diff

FULL, ROI, FALLBACK = "full", "roi", "fallback"
BORDER_PX = 3 + 2      # OpenCV's minDistanceToBorder (3 px) and the prediction's slack: such markers may leave


def subpix_corners(gray, corners, params, modules):
    """OpenCV 4.10's CORNER_REFINE_SUBPIX of markers (list of (4, 2)) on ``gray``: cornerSubPix with the
    window max(1, round(relativeCornerRefinmentWinSize x module)) capped at ``cornerRefinementWinSize``,
    the module the float32 perimeter / (4 x modules) (aruco_detector.cpp, getAverageModuleSize). Markers
    of one window size go through one call (cornerSubPix refines every point on its own)."""
    if not corners:
        return []
    q = np.asarray(corners, dtype=np.float32).reshape(-1, 4, 2)
    edges = q - q[:, [1, 2, 3, 0]]
    lengths = np.sqrt((edges * edges).sum(axis=-1, dtype=np.float32), dtype=np.float32)
    perimeter = ((lengths[:, 0] + lengths[:, 1]) + lengths[:, 2]) + lengths[:, 3]     # OpenCV's summation order
    module = perimeter / np.float32(4 * modules)
    rel = np.float32(params.relativeCornerRefinmentWinSize)
    win = np.minimum(np.maximum(1, np.rint(rel * module).astype(int)), params.cornerRefinementWinSize)
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, params.cornerRefinementMaxIterations,
                params.cornerRefinementMinAccuracy)
    out = q.copy()
    for w in np.unique(win):
        sel = np.flatnonzero(win == w)
        pts = np.ascontiguousarray(q[sel].reshape(-1, 1, 2))
        out[sel] = cv2.cornerSubPix(gray, pts, (int(w), int(w)), (-1, -1), criteria).reshape(-1, 4, 2)
    return [c.astype(float) for c in out]


def yaw_shift_px(u, K, dpsi):
    """Column shift (px) of image points at columns ``u`` after the camera yawed by ``dpsi`` (rad, to
    the left positive): the derivative of u = cx - fx tan(bearing) times -dpsi."""
    fx, cx = float(K[0, 0]), float(K[0, 2])
    t = (np.asarray(u, dtype=float) - cx) / fx
    return fx * (1.0 + t * t) * dpsi


def merge_boxes(boxes):
    """Overlapping or touching boxes (x0, y0, x1, y1), half-open ints, merged until none overlap."""
    boxes = [tuple(b) for b in boxes]
    merged = True
    while merged and len(boxes) > 1:
        merged = False
        out = []
        for b in boxes:
            for i, a in enumerate(out):
                if b[0] <= a[2] and a[0] <= b[2] and b[1] <= a[3] and a[1] <= b[3]:
                    out[i] = (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))
                    merged = True
                    break
            else:
                out.append(b)
        boxes = out
    return boxes


def union_box(boxes):
    return [(min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes), max(b[3] for b in boxes))]


class RoiTracker:
    """The previous frame's markers and the crops predicted from them (module docstring); ``roi`` are
    the ``roi.*`` parameters (agv_aruco.params.RoiParams)."""

    def __init__(self, roi):
        self.roi = roi
        self.reset()

    def reset(self):
        self.boxes = {}            # marker id -> (x0, y0, x1, y1) float px of its corners, last frame
        self.remembered = {}       # marker id -> (box moved to the last frame's view, frames since seen): lost ones
        self.shape = None
        self.theta_p = None
        self.heading = None
        self.stamp = None
        self.since_full = 0
        self.full_next = False     # a crop lost a marker (roi.lost_scan_same_frame false): scan the next frame whole

    def camera_yaw_change(self, theta_p, ekf_pose):
        """Yaw change (rad) of the camera since the last frame: platform plus robot heading (when known)."""
        dpsi = 0.0
        if self.theta_p is not None and theta_p is not None and math.isfinite(theta_p):
            dpsi += angle_diff(theta_p, self.theta_p)
        heading = None if ekf_pose is None else float(ekf_pose[2])
        if self.heading is not None and heading is not None and math.isfinite(heading):
            dpsi += angle_diff(heading, self.heading)
        return dpsi if math.isfinite(dpsi) else 0.0

    def plan(self, shape, K, theta_p=None, ekf_pose=None, stamp=None):
        """Crops (x0, y0, x1, y1) int px for this frame, or None for a full-frame scan, and the ids
        expected in them."""
        roi = self.roi
        if (not roi.enabled or not self.boxes or self.shape != tuple(shape) or self.full_next
                or self.since_full + 1 >= roi.full_scan_every):
            return None, set()
        if stamp is not None and self.stamp is not None and not 0.0 <= stamp - self.stamp <= roi.max_gap_s:
            return None, set()
        dpsi = self.camera_yaw_change(theta_p, ekf_pose)
        h, w = shape[:2]
        crops, expected = [], set()
        boxes = [(marker_id, box, True) for marker_id, box in self.boxes.items()]
        boxes += [(marker_id, box, False) for marker_id, (box, _age) in self.remembered.items()]
        for marker_id, (x0, y0, x1, y1), seen in boxes:
            du = yaw_shift_px(np.array([x0, x1]), K, dpsi)
            if seen and x0 + float(du[0]) >= BORDER_PX and x1 + float(du[1]) <= w - 1 - BORDER_PX:
                expected.add(marker_id)         # predicted inside the image: losing it calls for the fallback
            side = max(x1 - x0, y1 - y0)
            grow = (roi.margin_px + roi.margin_side_fraction * side
                    + roi.margin_motion_fraction * float(np.abs(du).max()))
            bx0, bx1 = x0 + float(du[0]) - grow, x1 + float(du[1]) + grow
            box = (max(int(math.floor(bx0)), 0), max(int(math.floor(y0 - grow)), 0),
                   min(int(math.ceil(bx1)) + 1, w), min(int(math.ceil(y1 + grow)) + 1, h))
            if box[2] - box[0] >= 2 and box[3] - box[1] >= 2:
                crops.append(box)
        if not crops:
            return None, set()
        # the image side the camera turns away from: what enters the view there since the last frame
        du_edge = float(yaw_shift_px(np.array([0.0, w - 1.0]), K, dpsi)[0 if dpsi > 0 else 1])
        if roi.entry_strip_px > 0 and abs(du_edge) >= 1.0:
            width = int(math.ceil(roi.entry_strip_px + (1.0 + roi.margin_motion_fraction) * abs(du_edge)))
            crops.append((0, 0, min(width, w), h) if du_edge > 0 else (max(w - width, 0), 0, w, h))
        crops = union_box(crops) if roi.crops == "union" else merge_boxes(crops)
        return crops, expected

    def update(self, shape, corners, ids, theta_p=None, ekf_pose=None, stamp=None, full=True, K=None):
        """Remember this frame's markers (finite corners only) and the state the next prediction starts from;
        markers not found in this frame but within ``roi.memory_frames`` of their last sighting keep their
        box (moved by the camera's yaw change, with ``K``) as a crop that is not expected to hold them."""
        dpsi = self.camera_yaw_change(theta_p, ekf_pose) if K is not None else 0.0
        lost = {m: (box, 0) for m, box in self.boxes.items()}
        lost.update(self.remembered)
        self.boxes = {}
        self.remembered = {}
        for c, marker_id in zip(corners, ids):
            c = np.asarray(c, dtype=float)
            if np.isfinite(c).all():
                lo, hi = c.min(axis=0), c.max(axis=0)
                self.boxes[int(marker_id)] = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
        for marker_id, ((x0, y0, x1, y1), age) in lost.items():
            if marker_id in self.boxes or age + 1 > self.roi.memory_frames or self.shape != tuple(shape):
                continue
            du = yaw_shift_px(np.array([x0, x1]), K, dpsi) if K is not None else np.zeros(2)
            self.remembered[marker_id] = ((x0 + float(du[0]), y0, x1 + float(du[1]), y1), age + 1)
        self.shape = tuple(shape)
        self.theta_p = theta_p if theta_p is not None and math.isfinite(theta_p) else None
        self.heading = None if ekf_pose is None or not math.isfinite(float(ekf_pose[2])) else float(ekf_pose[2])
        self.stamp = stamp
        self.since_full = 0 if full else self.since_full + 1
        if full:
            self.full_next = False


def detect_in_crops(detector, det_params, gray, crops):
    """OpenCV's markers (without corner refinement) found in the crops of ``gray``, corners offset back to
    the full image: (list of (4, 2) float, list of ids); a marker found twice keeps its first crop's.
    ``det_params`` (cv2.aruco.DetectorParameters of ``detector``) gets ``minMarkerPerimeterRate`` scaled
    per crop so that the smallest perimeter in pixels stays the full frame's."""
    base_rate = det_params.minMarkerPerimeterRate
    # OpenCV: minPerimeterPixels = int(rate x the larger side); half a pixel above it is robust to rounding
    min_perimeter = math.floor(float(np.float32(base_rate)) * max(gray.shape[:2])) + 0.5
    corners, ids, seen = [], [], set()
    try:
        for x0, y0, x1, y1 in crops:
            sub = gray[y0:y1, x0:x1]
            det_params.minMarkerPerimeterRate = min_perimeter / float(max(sub.shape[:2]))
            detector.setDetectorParameters(det_params)
            found, found_ids, _ = detector.detectMarkers(sub)
            if found_ids is None:
                continue
            for c, marker_id in zip(found, found_ids.reshape(-1)):
                if int(marker_id) in seen:
                    continue
                seen.add(int(marker_id))
                corners.append(np.asarray(c, dtype=float).reshape(4, 2) + (x0, y0))
                ids.append(int(marker_id))
    finally:
        det_params.minMarkerPerimeterRate = base_rate
        detector.setDetectorParameters(det_params)
    return corners, ids
