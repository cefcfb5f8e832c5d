"""Edge-line refinement of marker corners (beyond the paper; SPEC Sec. 3 needs sub-pixel corners).

OpenCV's CORNER_REFINE_SUBPIX is biased on small markers (its window reaches the inner bits: a
12 px marker comes out some 5 % too small, i.e. 12 cm too far at 2.5 m). Here each side of the
marker's black border is located to sub-pixel precision where the intensity profile across it
crosses half-way between the black border and the white quiet zone, a line is fitted through those
edge points (total least squares), and the corners are the intersections of neighbouring lines.
All markers of a frame are refined together (one remap, batched fits).
"""
import cv2
import numpy as np

NEXT = np.array([1, 2, 3, 0])    # side i runs from corner i to corner NEXT[i]
PREV = np.array([3, 0, 1, 2])


STEPS = np.linspace(-1.0, 1.0, 9)   # samples of each profile, in units of half a module across the side


def _edge_offsets(profiles, offsets):
    """Offset (along the normal) of the half-way crossing of each profile (..., S), dark to bright.

    Plain minimum/maximum instead of np.clip and flat indexing: this runs on every marker of every
    frame, so numpy's per-call overhead is most of its cost."""
    lo, hi = profiles.min(axis=-1), profiles.max(axis=-1)
    contrast = hi - lo
    level = (profiles - (0.5 * (lo + hi))[..., None]) / np.maximum(contrast, 1e-6)[..., None]
    n = profiles.shape[-1]
    first = np.minimum(np.maximum(np.argmax(level >= 0.0, axis=-1), 1), n - 1).ravel()
    rows = np.arange(first.size) * n + first
    flat_level, flat_off = level.ravel(), offsets.ravel()
    l0, l1 = flat_level[rows - 1], flat_level[rows]
    o0, o1 = flat_off[rows - 1], flat_off[rows]
    gap = l1 - l0
    frac = np.minimum(np.maximum(-l0 / np.where(np.abs(gap) > 1e-9, gap, 1.0), 0.0), 1.0)
    return (o0 + frac * (o1 - o0)).reshape(profiles.shape[:-1]), contrast


def _sides(corners):
    """Side start points, vectors and outward unit normals of markers (M, 4, 2) in image order."""
    a = corners
    d = corners[:, NEXT] - a
    length = np.sqrt(d[..., 0] ** 2 + d[..., 1] ** 2)
    n = np.stack([-d[..., 1], d[..., 0]], axis=-1) / np.maximum(length, 1e-9)[..., None]
    centre = corners.mean(axis=1, keepdims=True)
    outward = np.sign(np.sum(n * (a + d / 2.0 - centre), axis=-1, keepdims=True))
    return a, d, n * np.where(outward == 0, 1.0, outward), length


def _fit_lines(points, weights):
    """Weighted total-least-squares lines through points (L, P, 2): (mean (L, 2), direction (L, 2)).

    The direction is the principal axis of the 2x2 scatter matrix [[a, b], [b, c]], at the angle
    0.5 atan2(2b, a - c) (closed form, no eigen-solver)."""
    w = weights / np.maximum(weights.sum(axis=-1, keepdims=True), 1e-9)
    mean = np.einsum("lp,lpi->li", w, points)
    q = points - mean[:, None, :]
    qx, qy = q[..., 0], q[..., 1]
    a = (w * qx * qx).sum(axis=-1)
    b = (w * qx * qy).sum(axis=-1)
    c = (w * qy * qy).sum(axis=-1)
    angle = 0.5 * np.arctan2(2.0 * b, a - c)
    return mean, np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def _intersect(p, u, q, v):
    """Intersections of lines p + s u and q + r v (batched (L, 2)); NaN when parallel."""
    det = v[:, 0] * u[:, 1] - u[:, 0] * v[:, 1]
    rhs = q - p
    s = (v[:, 0] * rhs[:, 1] - rhs[:, 0] * v[:, 1]) / np.where(np.abs(det) > 1e-9, det, np.nan)
    return p + s[:, None] * u


def refine_pass(gray, corners, modules, fraction_range, points_per_side, min_contrast):
    """One refinement pass over markers (M, 4, 2); markers that fail keep their corners."""
    M = len(corners)
    a, d, n, length = _sides(corners)
    # half a module across each side: the across-side extent is the length of the neighbouring sides
    half = 0.25 * (length[:, PREV] + length[:, NEXT]) / modules      # (M, 4) px
    offsets = half[:, :, None, None] * STEPS                           # (M, 4, 1, S), same for every profile
    t = np.linspace(fraction_range[0], fraction_range[1], points_per_side)
    bases = a[:, :, None, :] + t[None, None, :, None] * d[:, :, None, :]          # (M, 4, P, 2)
    pts = bases[..., None, :] + offsets[..., None] * n[:, :, None, None, :]        # (M, 4, P, S, 2)
    flat = pts.reshape(1, -1, 2).astype(np.float32)
    profiles = cv2.remap(gray, flat[..., 0], flat[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    profiles = profiles.reshape(pts.shape[:4]).astype(np.float32)
    edge, contrast = _edge_offsets(profiles, np.broadcast_to(offsets, profiles.shape))
    edge_pts = bases + edge[..., None] * n[:, :, None, :]
    weights = (contrast >= min_contrast).astype(float)
    mean, direction = _fit_lines(edge_pts.reshape(M * 4, points_per_side, 2), weights.reshape(M * 4, -1))
    mean, direction = mean.reshape(M, 4, 2), direction.reshape(M, 4, 2)
    new = _intersect(mean[:, PREV].reshape(-1, 2), direction[:, PREV].reshape(-1, 2),   # corner i: sides i-1, i
                     mean.reshape(-1, 2), direction.reshape(-1, 2)).reshape(M, 4, 2)
    step = new - corners
    moved = np.sqrt(step[..., 0] ** 2 + step[..., 1] ** 2).max(axis=1)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(moved) & (moved <= half.min(axis=1) + 0.5) & (weights.sum(axis=-1).min(axis=1) >= 3)
    return np.where(ok[:, None, None], new, corners)


def refine_corners(gray, corners_list, modules, passes, fraction_range, points_per_side, min_contrast):
    """Corners of markers (list of (4, 2)) refined on their outer border edges, in the same order.

    ``modules`` is a marker's side in modules (bits + 2 border); each profile across a side spans
    half a module inside (the black border) and half a module outside (the white quiet zone).
    ``fraction_range`` (start, end) of each side is sampled at ``points_per_side`` profiles;
    profiles with less than ``min_contrast`` gray levels between min and max are ignored.
    """
    if len(corners_list) == 0:
        return []
    corners = np.asarray(corners_list, dtype=float).reshape(-1, 4, 2)
    for _ in range(passes):
        corners = refine_pass(gray, corners, modules, fraction_range, points_per_side, min_contrast)
    return list(corners)
