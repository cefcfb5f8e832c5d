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


def _edge_offsets(profiles, offsets):
    """Offset (along the normal) of the half-way crossing of each profile (..., S), dark to bright."""
    lo, hi = profiles.min(axis=-1, keepdims=True), profiles.max(axis=-1, keepdims=True)
    level = (profiles - (lo + hi) / 2.0) / np.maximum(hi - lo, 1e-6)
    n = profiles.shape[-1]
    first = np.clip(np.argmax(level >= 0.0, axis=-1), 1, n - 1).ravel()
    rows = np.arange(first.size) * n
    flat_level, flat_off = level.ravel(), offsets.ravel()
    l0, l1 = flat_level[rows + first - 1], flat_level[rows + first]
    o0, o1 = flat_off[rows + first - 1], flat_off[rows + first]
    frac = np.clip(-l0 / np.where(np.abs(l1 - l0) > 1e-9, l1 - l0, 1.0), 0.0, 1.0)
    return (o0 + frac * (o1 - o0)).reshape(profiles.shape[:-1]), (hi - lo)[..., 0]


def _sides(corners):
    """Side start points, vectors and outward unit normals of markers (M, 4, 2) in image order."""
    a = corners
    d = corners[:, NEXT] - a
    length = np.linalg.norm(d, axis=-1, keepdims=True)
    n = np.stack([-d[..., 1], d[..., 0]], axis=-1) / np.maximum(length, 1e-9)
    centre = corners.mean(axis=1, keepdims=True)
    outward = np.sign(np.sum(n * (a + d / 2.0 - centre), axis=-1, keepdims=True))
    return a, d, n * np.where(outward == 0, 1.0, outward), length[..., 0]


def _fit_lines(points, weights):
    """Weighted total-least-squares lines through points (L, P, 2): (mean (L, 2), direction (L, 2)).

    The direction is the principal axis of the 2x2 scatter matrix [[a, b], [b, c]], at the angle
    0.5 atan2(2b, a - c) (closed form, no eigen-solver)."""
    w = weights / np.maximum(weights.sum(axis=-1, keepdims=True), 1e-9)
    mean = np.einsum("lp,lpi->li", w, points)
    q = points - mean[:, None, :]
    a = np.einsum("lp,lp->l", w, q[..., 0] ** 2)
    b = np.einsum("lp,lp->l", w, q[..., 0] * q[..., 1])
    c = np.einsum("lp,lp->l", w, q[..., 1] ** 2)
    angle = 0.5 * np.arctan2(2.0 * b, a - c)
    return mean, np.column_stack([np.cos(angle), np.sin(angle)])


def _intersect(p, u, q, v):
    """Intersections of lines p + s u and q + r v (batched (L, 2)); NaN when parallel."""
    det = u[:, 0] * (-v[:, 1]) - (-v[:, 0]) * u[:, 1]
    rhs = q - p
    s = (rhs[:, 0] * (-v[:, 1]) - (-v[:, 0]) * rhs[:, 1]) / np.where(np.abs(det) > 1e-9, det, np.nan)
    return p + s[:, None] * u


def refine_pass(gray, corners, modules, fraction_range, points_per_side, min_contrast):
    """One refinement pass over markers (M, 4, 2); markers that fail keep their corners."""
    M = len(corners)
    a, d, n, length = _sides(corners)
    # half a module across each side: the across-side extent is the length of the neighbouring sides
    half = 0.25 * (length[:, PREV] + length[:, NEXT]) / modules      # (M, 4) px
    steps = np.linspace(-1.0, 1.0, 9)
    offsets = half[:, :, None, None] * np.broadcast_to(steps, (M, 4, points_per_side, len(steps)))
    t = np.linspace(fraction_range[0], fraction_range[1], points_per_side)
    bases = a[:, :, None, :] + t[None, None, :, None] * d[:, :, None, :]          # (M, 4, P, 2)
    pts = bases[..., None, :] + offsets[..., None] * n[:, :, None, None, :]        # (M, 4, P, S, 2)
    flat = pts.reshape(1, -1, 2).astype(np.float32)
    profiles = cv2.remap(gray, flat[..., 0], flat[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    profiles = profiles.reshape(pts.shape[:4]).astype(float)
    edge, contrast = _edge_offsets(profiles, offsets)
    edge_pts = bases + edge[..., None] * n[:, :, None, :]
    weights = (contrast >= min_contrast).astype(float)
    mean, direction = _fit_lines(edge_pts.reshape(M * 4, points_per_side, 2), weights.reshape(M * 4, -1))
    mean, direction = mean.reshape(M, 4, 2), direction.reshape(M, 4, 2)
    new = _intersect(mean[:, PREV].reshape(-1, 2), direction[:, PREV].reshape(-1, 2),   # corner i: sides i-1, i
                     mean.reshape(-1, 2), direction.reshape(-1, 2)).reshape(M, 4, 2)
    moved = np.linalg.norm(new - corners, axis=-1).max(axis=1)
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
