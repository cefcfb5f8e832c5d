"""Edge-line refinement of marker corners (beyond the paper; SPEC Sec. 3 needs sub-pixel corners).

OpenCV's CORNER_REFINE_SUBPIX is biased on small markers (its window reaches the inner bits: a
12 px marker comes out some 5 % too small, i.e. 12 cm too far at 2.5 m). Here each side of the
marker's black border is located to sub-pixel precision where the intensity profile across it
crosses half-way between the black border and the white quiet zone, a line is fitted through those
edge points (total least squares), and the corners are the intersections of neighbouring lines.
All markers of a frame are refined together (one remap, batched fits).
"""
import functools

import cv2
import numpy as np

NEXT = np.array([1, 2, 3, 0])    # side i runs from corner i to corner NEXT[i]
PREV = np.array([3, 0, 1, 2])



# Points are complex numbers x + iy throughout (one numpy call does both coordinates) and the profile
# samples are the leading axis, (S, M, 4, P), so that min/max/argmax over a profile are element-wise
# over S arrays: numpy's fixed per-call cost and its slow reductions along short last axes were most
# of a pass's time over the ~14 markers of a frame.


@functools.lru_cache(maxsize=8)
def _profile_steps(profile):
    """Offsets of a profile's samples across a side, in modules, as a column (S, 1, 1, 1) for the
    (S, M, 4, P) layout, from ``profile`` = (start, end, samples) (read-only, cached)."""
    steps = np.linspace(float(profile[0]), float(profile[1]), int(profile[2])).reshape(-1, 1, 1, 1)
    steps.setflags(write=False)
    return steps


@functools.lru_cache(maxsize=8)
def _side_fractions(start, end, count):
    """Where each side is sampled, ``count`` values from ``start`` to ``end`` (read-only, cached)."""
    t = np.linspace(start, end, count)
    t.setflags(write=False)
    return t


@functools.lru_cache(maxsize=32)
def _flat_index(shape):
    """np.arange(prod(shape)).reshape(shape), read-only, cached per shape."""
    index = np.arange(int(np.prod(shape))).reshape(shape)
    index.setflags(write=False)
    return index


def _edge_offsets(profiles, module, steps):
    """Offset (along the normal, px) of the half-way crossing of each profile (S, M, 4, P), dark to
    bright, sampled at ``module`` (M, 4) px x ``steps`` (S, 1, 1, 1) modules; and the contrast
    (max - min) of each profile.

    The crossing is the first sample at or above the mid level, linearly interpolated from the one
    before it (clamped to the profile)."""
    lo, hi = profiles.min(axis=0), profiles.max(axis=0)
    mid = 0.5 * (lo + hi)
    first = np.maximum(np.argmax(profiles >= mid, axis=0), 1)      # argmax <= S - 1 already
    rows = first * mid.size + _flat_index(mid.shape)
    flat = profiles.ravel()
    p0, p1 = flat[rows - mid.size], flat[rows]
    gap = p1 - p0
    frac = np.minimum(np.maximum((mid - p0) / np.where(gap != 0.0, gap, 1.0), 0.0), 1.0)
    step = float(steps[1, 0, 0, 0] - steps[0, 0, 0, 0])
    return module[..., None] * (float(steps[0, 0, 0, 0]) + step * (first - 1 + frac)), hi - lo


def _sides(z):
    """Side vectors, outward unit normals and lengths of markers (M, 4) complex corners, image order.

    A marker is convex (the detector's rule), so one winding sign per marker (its signed area,
    Im(sum conj(z_i) d_i)) turns every side's normal outwards: i d points inwards for a positive area."""
    d = z[:, NEXT] - z
    length = np.abs(d)
    winding = np.sign((z.conj() * d).imag.sum(axis=1, keepdims=True))
    return d, d * (-1j * (winding / np.maximum(length, 1e-9))), length


def _fit_lines(points, weights):
    """Weighted total-least-squares lines through complex points (..., P): (mean (...), unit
    direction (...)). The direction is the principal axis of the scatter matrix [[a, b], [b, c]], at
    the angle 0.5 atan2(2b, a - c) = 0.5 arg(sum w q^2) (closed form, no eigen-solver; the angle
    does not depend on the weights' scale)."""
    mean = (weights * points).sum(axis=-1) / np.maximum(weights.sum(axis=-1), 1e-9)
    q = points - mean[..., None]
    return mean, np.exp(0.5j * np.angle((weights * q * q).sum(axis=-1)))


def _intersect(p, u, q, v):
    """Intersections of lines p + s u and q + r v (complex, any shape); NaN when parallel."""
    det = (v.conj() * u).imag
    s = (v.conj() * (q - p)).imag / np.where(np.abs(det) > 1e-9, det, np.nan)
    return p + s * u


def refine_pass(gray, corners, modules, fraction_range, points_per_side, min_contrast, profile):
    """One refinement pass over markers (M, 4, 2); markers that fail keep their corners."""
    z = np.ascontiguousarray(corners, dtype=np.float64).view(np.complex128)[..., 0]      # (M, 4)
    d, n, length = _sides(z)
    # one module across each side: the across-side extent is the length of the neighbouring sides
    module = (0.5 / modules) * (length[:, PREV] + length[:, NEXT])    # (M, 4) px
    t = _side_fractions(float(fraction_range[0]), float(fraction_range[1]), int(points_per_side))
    steps = _profile_steps(tuple(profile))
    bases = z[..., None] + t * d[..., None]                            # (M, 4, P)
    pts = bases + steps * (module * n)[..., None]                      # (S, M, 4, P)
    grid = pts.view(np.float64).reshape(1, -1, 2).astype(np.float32)
    profiles = cv2.remap(gray, grid, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    edge, contrast = _edge_offsets(profiles.reshape(pts.shape).astype(np.float32), module, steps)
    weights = contrast >= min_contrast
    mean, direction = _fit_lines(bases + edge * n[..., None], weights)          # (M, 4) each
    new = _intersect(mean[:, PREV], direction[:, PREV], mean, direction)        # corner i: sides i-1, i
    moved = np.abs(new - z).max(axis=1)
    with np.errstate(invalid="ignore"):      # NaN moves (parallel lines) fail the test
        ok = (moved <= 0.5 * module.min(axis=1) + 0.5) & (weights.sum(axis=-1).min(axis=1) >= 3)
    return np.where(ok[:, None, None], new.view(np.float64).reshape(-1, 4, 2), corners)


def refine_corners(gray, corners_list, modules, passes, fraction_range, points_per_side, min_contrast, profile):
    """Corners of markers (list of (4, 2)) refined on their outer border edges, in the same order.

    ``modules`` is a marker's side in modules (bits + 2 border); each profile across a side runs from
    ``profile[0]`` modules (negative: inside, in the black border) to ``profile[1]`` modules (outside,
    in the white quiet zone) in ``profile[2]`` samples. ``fraction_range`` (start, end) of each side
    is sampled at ``points_per_side`` profiles; profiles with less than ``min_contrast`` gray levels
    between min and max are ignored.
    """
    if len(corners_list) == 0:
        return []
    corners = np.asarray(corners_list, dtype=float).reshape(-1, 4, 2)
    return list(refine_array(gray, corners, modules, passes, fraction_range, points_per_side, min_contrast, profile))


def refine_array(gray, corners, modules, passes, fraction_range, points_per_side, min_contrast, profile):
    """``refine_corners`` on an array of markers (M, 4, 2) -> (M, 4, 2)."""
    for _ in range(passes):
        corners = refine_pass(gray, corners, modules, fraction_range, points_per_side, min_contrast, profile)
    return corners
