"""Model-based corner refinement of small markers on their known bit pattern (beyond the paper).

``refine.py`` places each side of a marker where an intensity profile across the black border's
outer edge crosses half-way between the profile's darkest and brightest samples. On a device face
the white quiet zone beside the marker is only 0.39 module wide (0.65 px on a 12 px marker), never
reaches the white level and is followed by the neighbouring face: the crossing lands inside and the
corners of a 12-20 px marker come out ~0.4 px inside on average, single corners 1-2 px off.

Here the marker's decoded id gives its whole 7 x 7 module pattern (dictionary bits, black border),
so every module boundary with different colours on its two sides is an edge at a known place of
the marker plane (u = k or v = k, in modules). The fit, per marker:

1. coarse: the four sides are moved outwards/inwards in quarter modules (left/right and top/bottom
   pairs, two rounds) to maximise the correlation of the image at 4 points per module (and a ring
   just outside, in the quiet zone) with the known pattern: recovers sides that the edge lines put
   a module off;
2. fine (``passes`` times): one profile across the middle of every edge segment, its half-way
   crossing at one grey level for the whole marker (the medians of the profiles' darkest and
   brightest samples), and a linear least-squares update of the homography (8 parameters) that
   puts every crossing on its model line, plus one "erosion" parameter in px that shifts every
   dark-to-bright crossing against its bright-to-dark ones (it absorbs a wrong grey level and the
   blur's effect on it, so the levels need not be known: they cancel between the two polarities).

The corners are the homography's images of the marker's outer corners. Only inner edges and the
outer edge are used; the region beyond the quiet zone is never modelled.
"""
import functools

import cv2
import numpy as np

MARKER_CORNERS = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])    # x modules: TL, TR, BR, BL


@functools.lru_cache(maxsize=256)
def marker_bits(aruco_dict_name, marker_id, modules):
    """The marker's ``modules`` x ``modules`` pattern (1 = white, border included), read-only."""
    aruco_dict = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, aruco_dict_name))
    image = cv2.aruco.generateImageMarker(aruco_dict, int(marker_id), modules, borderBits=1)
    bits = (image > 127).astype(np.int8)
    bits.setflags(write=False)
    return bits


@functools.lru_cache(maxsize=256)
def _edges(bits_bytes, n):
    """Edge samples of a pattern: marker coords (E, 2) of the segment midpoints, axis (E,) (0: on a
    line u = k, 1: v = k), polarity (E,) (+1 when white lies on the + side), outer-edge flag."""
    bits = np.frombuffer(bits_bytes, dtype=np.int8).reshape(n, n)
    pad = np.ones((n + 2, n + 2), np.int8)      # outside: the white quiet zone
    pad[1:-1, 1:-1] = bits
    pts, axis, pol = [], [], []
    for k in range(0, n + 1):
        for j in range(n):
            a, b = pad[j + 1, k], pad[j + 1, k + 1]     # left / right of u = k
            if a != b:
                pts.append((k, j + 0.5))
                axis.append(0)
                pol.append(1.0 if b > a else -1.0)
            a, b = pad[k, j + 1], pad[k + 1, j + 1]     # above / below v = k
            if a != b:
                pts.append((j + 0.5, k))
                axis.append(1)
                pol.append(1.0 if b > a else -1.0)
    out = (np.array(pts, float).reshape(-1, 2), np.array(axis), np.array(pol))
    for a in out:
        a.setflags(write=False)
    return out


@functools.lru_cache(maxsize=256)
def _coarse_points(bits_bytes, n):
    """Marker coords (P, 2) of the coarse score's samples (4 per module, a ring 0.2 module outside)
    and the pattern there, mean-free (P,)."""
    bits = np.frombuffer(bits_bytes, dtype=np.int8).reshape(n, n)
    sub = np.array([[-0.25, -0.25], [0.25, -0.25], [0.25, 0.25], [-0.25, 0.25]])
    jj, ii = np.mgrid[0:n, 0:n]
    centres = np.column_stack([ii.ravel() + 0.5, jj.ravel() + 0.5])
    pts = (centres[:, None, :] + sub[None, :, :]).reshape(-1, 2)
    val = np.repeat(bits.ravel().astype(float), 4)
    t = np.arange(n) + 0.5
    ring = np.vstack([np.column_stack([t, np.full(n, -0.2)]), np.column_stack([t, np.full(n, n + 0.2)]),
                      np.column_stack([np.full(n, -0.2), t]), np.column_stack([np.full(n, n + 0.2), t])])
    pts = np.vstack([pts, ring])
    val = np.concatenate([val, np.ones(len(ring))])
    val = val - val.mean()
    pts.setflags(write=False)
    val.setflags(write=False)
    return pts, val


def _apply(H, m):
    """Points (N, 2) mapped by the homography H (element-wise: BLAS calls on such small products cost
    more than the arithmetic, milliseconds with a busy thread pool)."""
    u, v = m[:, 0], m[:, 1]
    w = H[2, 0] * u + H[2, 1] * v + H[2, 2]
    return np.column_stack([(H[0, 0] * u + H[0, 1] * v + H[0, 2]) / w, (H[1, 0] * u + H[1, 1] * v + H[1, 2]) / w])


def _mul3(a, b):
    """3x3 matrix product on Python floats (see ``_apply``)."""
    a, b = a.tolist(), b.tolist()
    return np.array([[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)])


def _inv3(a):
    """3x3 inverse by the adjugate (see ``_apply``); raises ZeroDivisionError when singular."""
    (p, q, r), (s, t, u), (v, w, x) = a.tolist()
    cof = [[t * x - u * w, r * w - q * x, q * u - r * t], [u * v - s * x, p * x - r * v, r * s - p * u],
           [s * w - t * v, q * v - p * w, p * t - q * s]]
    det = p * cof[0][0] + q * cof[1][0] + r * cof[2][0]
    return np.array(cof) / det


def _sample(gray, px):
    """Bilinear samples of ``gray`` at points (N, 2) px (float64)."""
    px = np.asarray(px, dtype=np.float32).reshape(-1, 1, 2)
    return cv2.remap(gray, px, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE).reshape(-1).astype(float)


def _homography(corners, n):
    src = (MARKER_CORNERS * n).astype(np.float32)
    return cv2.getPerspectiveTransform(src, np.asarray(corners, dtype=np.float32)).astype(float)


def coarse_sides(gray, H, bits_bytes, n, offsets, rounds=2):
    """Outward shifts (left, top, right, bottom) in modules of the marker's sides under ``H`` that
    maximise the correlation of the image with the pattern (module docstring, step 1): each round
    scores every offset of every side with the other sides kept (one batch), then moves each side to
    its best; returns the shifted outline's corners (4, 2) px."""
    pts, val = _coarse_points(bits_bytes, n)
    o = np.zeros(4)
    offsets = np.asarray(offsets, dtype=float)
    k = len(offsets)
    for _ in range(rounds):
        cand = np.repeat(o[None, :], 4 * k, axis=0)
        for side in range(4):
            cand[side * k:(side + 1) * k, side] += offsets
        su = (n + cand[:, 0] + cand[:, 2]) / n
        sv = (n + cand[:, 1] + cand[:, 3]) / n
        mu = su[:, None] * pts[None, :, 0] - cand[:, 0:1]
        mv = sv[:, None] * pts[None, :, 1] - cand[:, 1:2]
        s = _sample(gray, _apply(H, np.column_stack([mu.ravel(), mv.ravel()]))).reshape(4 * k, -1)
        s -= s.mean(axis=1, keepdims=True)
        score = ((s * val).sum(axis=1) / np.maximum(np.sqrt((s * s).sum(axis=1)), 1e-9)).reshape(4, k)
        o = o + offsets[np.argmax(score, axis=1)]
    outline = np.array([[-o[0], -o[1]], [n + o[2], -o[1]], [n + o[2], n + o[3]], [-o[0], n + o[3]]])
    return _apply(H, outline)


def fine_fit(gray, H, bits_bytes, n, passes, samples, span, outlier_modules=0.25):
    """``passes`` linear updates of ``H`` on the crossings of every pattern edge (module docstring,
    step 2). Returns the new H, or None when the fit is degenerate (too few edges, no contrast)."""
    m, axis, pol = _edges(bits_bytes, n)
    if len(m) < 12:
        return None
    s = np.linspace(-span, span, samples)
    normal = np.zeros((len(m), 2))
    normal[axis == 0, 0] = 1.0
    normal[axis == 1, 1] = 1.0
    centred = n / 2.0
    T = np.array([[1.0, 0.0, -centred], [0.0, 1.0, -centred], [0.0, 0.0, 1.0]])
    T_inv = np.array([[1.0, 0.0, centred], [0.0, 1.0, centred], [0.0, 0.0, 1.0]])
    index = np.arange(len(m))
    for _ in range(passes):
        ends = _apply(H, np.vstack([m - 0.5 * normal, m + 0.5 * normal]))
        px_per_module = np.sqrt(((ends[len(m):] - ends[:len(m)]) ** 2).sum(axis=1))
        grid = (m[None, :, :] + s[:, None, None] * normal[None, :, :]).reshape(-1, 2)
        prof = _sample(gray, _apply(H, grid)).reshape(len(s), len(m))
        lo_raw, hi_raw = prof.min(axis=0), prof.max(axis=0)
        if float(np.median(hi_raw) - np.median(lo_raw)) <= 1.0:
            return None
        mid = 0.5 * (np.median(lo_raw) + np.median(hi_raw))
        flipped = prof * pol[None, :]                    # dark to bright along +s
        level = pol * mid
        above = flipped >= level[None, :]
        first = np.clip(np.argmax(above, axis=0), 1, len(s) - 1)
        p0, p1 = flipped[first - 1, index], flipped[first, index]
        frac = np.clip((level - p0) / np.where(p1 != p0, p1 - p0, 1.0), 0.0, 1.0)
        crossing = s[first - 1] + (s[1] - s[0]) * frac                 # modules along the normal
        # only profiles that cross the level from below inside their span (not all bright or all dark)
        valid = (p0 < level) & (p1 >= level)
        if int(valid.sum()) < 12:
            return None
        A, crossing = _design(m[valid], axis[valid], pol[valid], px_per_module[valid], crossing[valid], centred)
        ok, x = cv2.solve(A, crossing.reshape(-1, 1), flags=cv2.DECOMP_SVD)
        if ok:          # one refit without the crossings the fit does not explain (another edge's)
            keep = np.abs((A * x.reshape(1, -1)).sum(axis=1) - crossing) <= outlier_modules
            if int(keep.sum()) >= 12 and not keep.all():
                ok, x = cv2.solve(A[keep], crossing[keep].reshape(-1, 1), flags=cv2.DECOMP_SVD)
        x = x.ravel()
        if not ok or not np.isfinite(x).all():
            return None
        G_inv = np.array([[1.0 - x[0], -x[1], -x[2]], [-x[3], 1.0 - x[4], -x[5]], [-x[6], -x[7], 1.0]])
        H = _mul3(_mul3(_mul3(H, T_inv), _inv3(G_inv)), T)
    return H


def _design(m, axis, pol, px_per_module, crossing, centred):
    """Linear system (E, 9) of ``fine_fit``'s update for edge samples at marker coords ``m`` whose
    crossings lie ``crossing`` modules along their normals; returns (A, crossing)."""
    iu = axis == 0
    iv = ~iu
    u = m[:, 0] + np.where(iu, crossing, 0.0) - centred
    v = m[:, 1] + np.where(iu, 0.0, crossing) - centred
    A = np.zeros((len(m), 9))
    # the corrected homography H' = H T^-1 G T; to first order the crossing's coordinate along its
    # normal under G^-1 = I - D is  x_axis - (D row) . [u, v, 1] + x_axis (d6 u + d7 v)
    A[iu, 0], A[iu, 1], A[iu, 2] = u[iu], v[iu], 1.0
    A[iu, 6], A[iu, 7] = -u[iu] * u[iu], -u[iu] * v[iu]
    A[iv, 3], A[iv, 4], A[iv, 5] = u[iv], v[iv], 1.0
    A[iv, 6], A[iv, 7] = -v[iv] * u[iv], -v[iv] * v[iv]
    A[:, 8] = pol / px_per_module                          # erosion e px towards the dark side
    return A, crossing


def refine_pattern(gray, corners, bits, offsets=(-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0), passes=3,
                   samples=9, span=0.5, max_move_modules=1.0):
    """Corners (4, 2) px of one marker refined on its known ``bits`` pattern (module docstring), started
    from ``corners`` (OpenCV's: the edge lines of refine.py can skew a small marker's quad by a module,
    which the coarse step's parallel side shifts do not undo); None when the fit fails or its corners
    end more than ``max_move_modules`` from the coarse step's outline (the fine fit did not converge)."""
    corners = np.asarray(corners, dtype=float).reshape(4, 2)
    n = int(bits.shape[0])
    key = np.ascontiguousarray(bits, dtype=np.int8).tobytes()
    try:
        outline = coarse_sides(gray, _homography(corners, n), key, n, tuple(offsets))
        H = fine_fit(gray, _homography(outline, n), key, n, passes, samples, span)
    except (cv2.error, ZeroDivisionError):
        return None
    if H is None:
        return None
    new = _apply(H, MARKER_CORNERS * n)
    module = np.sqrt(((outline - outline[[1, 2, 3, 0]]) ** 2).sum(axis=1)).mean() / n
    if not np.isfinite(new).all() or np.abs(new - outline).max() > max_move_modules * module:
        return None
    return new
