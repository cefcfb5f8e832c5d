"""Model-based corner refinement of small markers on their known bit pattern (beyond the paper).

``refine.py`` places each side of a marker where an intensity profile across the black border's
outer edge crosses half-way between the profile's darkest and brightest samples. On a device face
the white quiet zone beside the marker is only 0.39 module wide (0.65 px on a 12 px marker), never
reaches the white level and is followed by the neighbouring face: the crossing lands inside and the
corners of a 12-20 px marker come out ~0.4 px inside on average, single corners 1-2 px off.

Here the marker's decoded id gives its whole 7 x 7 module pattern (dictionary bits, black border),
so every module boundary with different colours on its two sides is an edge at a known place of
the marker plane (u = k or v = k, in modules). The fit, per marker:

1. coarse: the four sides are moved outwards/inwards in quarter modules (up to one module, each side
   scored with the others kept) to maximise the correlation of the image at 4 points per module
   (and a ring just outside, in the quiet zone) with the known pattern, from OpenCV's corners;
2. fine (``passes`` times, 2): one profile across the middle of every edge segment, its half-way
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


@functools.lru_cache(maxsize=8)
def _coarse_points(n):
    """Marker coords (P, 2) of the coarse score's samples: 4 per module, then a ring 0.2 module outside."""
    sub = np.array([[-0.25, -0.25], [0.25, -0.25], [0.25, 0.25], [-0.25, 0.25]])
    jj, ii = np.mgrid[0:n, 0:n]
    centres = np.column_stack([ii.ravel() + 0.5, jj.ravel() + 0.5])
    pts = (centres[:, None, :] + sub[None, :, :]).reshape(-1, 2)
    t = np.arange(n) + 0.5
    ring = np.vstack([np.column_stack([t, np.full(n, -0.2)]), np.column_stack([t, np.full(n, n + 0.2)]),
                      np.column_stack([np.full(n, -0.2), t]), np.column_stack([np.full(n, n + 0.2), t])])
    pts = np.vstack([pts, ring])
    pts.setflags(write=False)
    return pts


@functools.lru_cache(maxsize=256)
def _coarse_values(bits_bytes, n):
    """The pattern at ``_coarse_points(n)`` (white 1, the ring white), mean-free (P,)."""
    bits = np.frombuffer(bits_bytes, dtype=np.int8).reshape(n, n)
    val = np.concatenate([np.repeat(bits.ravel().astype(float), 4), np.ones(4 * n)])
    val = val - val.mean()
    val.setflags(write=False)
    return val


def _apply(H, m):
    """Points (..., N, 2) mapped by homographies H (..., 3, 3) (element-wise: BLAS calls on such small
    products cost more than the arithmetic, milliseconds with a busy thread pool)."""
    H = H[..., None, :, :]
    u, v = m[..., 0], m[..., 1]
    w = H[..., 2, 0] * u + H[..., 2, 1] * v + H[..., 2, 2]
    out = np.empty(w.shape + (2,))          # written in place: np.stack's Python wrapper costs more than the sums
    np.divide(H[..., 0, 0] * u + H[..., 0, 1] * v + H[..., 0, 2], w, out=out[..., 0])
    np.divide(H[..., 1, 0] * u + H[..., 1, 1] * v + H[..., 1, 2], w, out=out[..., 1])
    return out


def _matmul3(a, b):
    """Stacked 3x3 products (..., 3, 3) without BLAS."""
    return np.einsum("...ij,...jk->...ik", a, b)


SAMPLE_ROW = 1024     # cv2.remap wants maps below 32767 rows and columns: points go in rows of this many


def _sample(gray, px):
    """Bilinear samples of ``gray`` at points (..., 2) px, float64 of shape (...)."""
    shape = px.shape[:-1]
    flat = np.asarray(px, dtype=np.float32).reshape(-1, 2)
    count = len(flat)
    rows = -(-count // SAMPLE_ROW)
    grid = np.zeros((rows * SAMPLE_ROW, 2), dtype=np.float32)
    grid[:count] = flat
    out = cv2.remap(gray, grid.reshape(rows, SAMPLE_ROW, 2), None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return out.reshape(-1)[:count].reshape(shape).astype(float)


def _homographies(corners, n):
    """Homographies (M, 3, 3) from marker coords (modules) to the corners (M, 4, 2); NaN where degenerate."""
    src = (MARKER_CORNERS * n).astype(np.float32)
    out = np.full((len(corners), 3, 3), np.nan)
    for i, c in enumerate(corners):
        if np.isfinite(c).all():
            try:
                out[i] = cv2.getPerspectiveTransform(src, np.asarray(c, dtype=np.float32))
            except cv2.error:
                pass
    return out


def coarse_sides(gray, H, val, n, offsets, rounds=1):
    """Outward shifts (left, top, right, bottom) in modules of the markers' sides under ``H`` (M, 3, 3)
    that maximise the correlation of the image with each pattern ``val`` (M, P) at ``_coarse_points``
    (module docstring, step 1): each round scores every offset of every side with the other sides
    kept, then moves each side to its best. Returns the shifted outlines' corners (M, 4, 2) px."""
    pts = _coarse_points(n)
    M, k = len(H), len(offsets)
    offsets = np.asarray(offsets, dtype=float)
    o = np.zeros((M, 4))
    step = np.zeros((4 * k, 4))
    for side in range(4):
        step[side * k:(side + 1) * k, side] = offsets
    for _ in range(rounds):
        cand = o[:, None, :] + step[None, :, :]                                   # (M, 4k, 4)
        su = (n + cand[..., 0] + cand[..., 2]) / n
        sv = (n + cand[..., 1] + cand[..., 3]) / n
        mm = np.empty(su.shape + pts.shape)                                       # (M, 4k, P, 2)
        np.subtract(su[..., None] * pts[:, 0], cand[..., 0:1], out=mm[..., 0])
        np.subtract(sv[..., None] * pts[:, 1], cand[..., 1:2], out=mm[..., 1])
        s = _sample(gray, _apply(H[:, None], mm))                                 # (M, 4k, P)
        s -= s.mean(axis=-1, keepdims=True)
        score = (s * val[:, None, :]).sum(axis=-1) / np.maximum(np.sqrt((s * s).sum(axis=-1)), 1e-9)
        o = o + offsets[np.argmax(score.reshape(M, 4, k), axis=-1)]
    sides = np.concatenate([-o[:, :2], n + o[:, 2:]], axis=1)           # (M, 4): left, top, right, bottom lines
    outline = sides[:, [[0, 1], [2, 1], [2, 3], [0, 3]]]                 # TL, TR, BR, BL (M, 4, 2)
    return _apply(H, outline)


def fine_fit(gray, H, m, axis, pol, mask, n, passes, samples, span, outlier_modules=0.25, min_edges=12):
    """``passes`` linear updates of the homographies H (M, 3, 3) on the crossings of every pattern edge
    (module docstring, step 2); edges (M, E) padded, ``mask`` marks the real ones. Returns (H, ok (M,)).

    Everything that does not change between passes (sample points in marker coordinates, the index
    grids, the masks of the two edge directions) is built once: the cost of this fit is the number of
    numpy calls, not their size (a few markers of ~60 edges)."""
    M, E = mask.shape
    s = np.linspace(-span, span, samples)
    step = s[1] - s[0]
    iu = axis == 0
    fu = iu.astype(float)                                                                  # (M, E) 1 on u = k
    fv = 1.0 - fu
    normal = np.stack([fu, fv], axis=-1)                                                   # (M, E, 2)
    c = n / 2.0
    T = np.array([[1.0, 0.0, -c], [0.0, 1.0, -c], [0.0, 0.0, 1.0]])
    T_inv = np.array([[1.0, 0.0, c], [0.0, 1.0, c], [0.0, 0.0, 1.0]])
    ends_m = np.concatenate([m - 0.5 * normal, m + 0.5 * normal], axis=1)                  # (M, 2E, 2)
    grid = (m[:, None] + s[None, :, None, None] * normal[:, None]).reshape(M, -1, 2)       # (M, S E, 2)
    mu, mv = m[..., 0] - c, m[..., 1] - c
    rows, cols = np.arange(M)[:, None], np.arange(E)[None, :]
    ok = np.ones(M, dtype=bool)
    eye_rows = np.zeros((M, 3, 3))
    eye_rows[:, 2, 2] = 1.0
    for _ in range(passes):
        ends = _apply(H, ends_m)
        d = ends[:, E:] - ends[:, :E]
        px_per_module = np.sqrt((d * d).sum(axis=-1))                                      # (M, E)
        prof = _sample(gray, _apply(H, grid)).reshape(M, samples, E)
        med = _masked_median(np.stack([prof.min(axis=1), prof.max(axis=1)]), mask)       # (2, M) lo, hi
        ok &= (med[1] - med[0]) > 1.0
        level = pol * (0.5 * (med[0] + med[1]))[:, None]                                  # (M, E)
        flipped = prof * pol[:, None, :]                                                  # dark to bright along +s
        first = np.minimum(np.maximum(np.argmax(flipped >= level[:, None, :], axis=1), 1), samples - 1)  # (M, E)
        p0 = flipped[rows, first - 1, cols]
        p1 = flipped[rows, first, cols]
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.minimum(np.maximum((level - p0) / np.where(p1 != p0, p1 - p0, 1.0), 0.0), 1.0)
            valid = mask & (p0 < level) & (p1 >= level)                                   # crossing inside the span
            crossing = s[first - 1] + step * frac                                          # modules along the normal
            u = mu + fu * crossing
            v = mv + fv * crossing
            x_axis = fu * u + fv * v
            # the corrected homography H' = H T^-1 G T; to first order the crossing's coordinate along its
            # normal under G^-1 = I - D is  x_axis - (D row) . [u, v, 1] + x_axis (d6 u + d7 v)
            A = np.stack([fu * u, fu * v, fu, fv * u, fv * v, fv, -x_axis * u, -x_axis * v,
                          pol / np.maximum(px_per_module, 1e-9)], axis=-1)    # last: erosion e px towards the dark
        A[~np.isfinite(A)] = 0.0
        crossing = np.where(np.isfinite(crossing), crossing, 0.0)
        x = _weighted_solve(A, crossing, valid)
        resid = np.abs(np.einsum("mei,mi->me", A, x) - crossing)
        keep = valid & (resid <= outlier_modules)                  # one refit without another edge's crossings
        refit = keep.sum(axis=1) >= min_edges
        x = np.where(refit[:, None], _weighted_solve(A, crossing, np.where(refit[:, None], keep, valid)), x)
        ok &= (valid.sum(axis=1) >= min_edges) & np.isfinite(x).all(axis=1)
        x = np.where(ok[:, None], x, 0.0)
        G_inv = eye_rows.copy()
        G_inv.reshape(M, 9)[:, :8] = -x[:, :8]
        G_inv[:, 0, 0] += 1.0
        G_inv[:, 1, 1] += 1.0
        H = _matmul3(_matmul3(_matmul3(H, T_inv), _inv3(G_inv)), T)
    return H, ok & np.isfinite(H).all(axis=(1, 2))


def _masked_median(values, mask):
    """Median per row (..., M) of ``values`` (..., M, E) over the entries where ``mask`` (M, E) (NaN for none)."""
    counts = mask.sum(axis=1)
    ordered = np.sort(np.where(mask, values, np.inf), axis=-1)
    rows = np.arange(mask.shape[0])
    lo = ordered[..., rows, np.maximum((counts - 1) // 2, 0)]
    hi = ordered[..., rows, np.maximum(counts // 2, 0)]
    return np.where(counts > 0, 0.5 * (lo + hi), np.nan)


# inv(a)[i, j] = a[j1, i1] a[j2, i2] - a[j1, i2] a[j2, i1] (k1 = k + 1, k2 = k + 2 mod 3), on a flattened
_INV_P, _INV_Q, _INV_R, _INV_S = (np.array([[3 * ((j + dj) % 3) + (i + di) % 3 for i in range(3) for j in range(3)]])[0]
                                  for dj, di in ((1, 1), (2, 2), (1, 2), (2, 1)))


def _inv3(a):
    """Stacked 3x3 inverses (..., 3, 3) by the adjugate, all nine cofactors in one indexed product
    (np.linalg.inv costs milliseconds here with a busy thread pool); NaN where singular."""
    f = a.reshape(a.shape[:-2] + (9,))
    adj = f[..., _INV_P] * f[..., _INV_Q] - f[..., _INV_R] * f[..., _INV_S]          # (..., 9), row-major
    det = (f[..., :3] * adj[..., [0, 3, 6]]).sum(axis=-1)
    with np.errstate(all="ignore"):
        return (adj / np.where(det != 0.0, det, np.nan)[..., None]).reshape(a.shape)


def _weighted_solve(A, b, w):
    """Least squares per marker over the rows where ``w``: (M, 9), NaN where singular."""
    Aw = A * w[..., None]
    AtA = np.einsum("mei,mej->mij", Aw, A) + 1e-9 * np.eye(A.shape[-1])
    Atb = np.einsum("mei,me->mi", Aw, b)
    x = np.full(Atb.shape, np.nan)
    try:
        return np.linalg.solve(AtA, Atb[..., None])[..., 0]
    except np.linalg.LinAlgError:          # one singular system: solve them one by one
        for i in range(len(A)):
            try:
                x[i] = np.linalg.solve(AtA[i], Atb[i])
            except np.linalg.LinAlgError:
                pass
        return x


def _stacked_edges(bits_list, n):
    """Edges of several markers, padded: (m (M, E, 2), axis (M, E), pol (M, E), mask (M, E))."""
    edges = [_edges(np.ascontiguousarray(b, dtype=np.int8).tobytes(), n) for b in bits_list]
    E = max(len(e[0]) for e in edges)
    M = len(edges)
    m, axis, pol, mask = np.zeros((M, E, 2)), np.zeros((M, E), int), np.ones((M, E)), np.zeros((M, E), bool)
    for i, (mi, ai, pi) in enumerate(edges):
        m[i, :len(mi)], axis[i, :len(mi)], pol[i, :len(mi)], mask[i, :len(mi)] = mi, ai, pi, True
    return m, axis, pol, mask


COARSE_OFFSETS = (-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0)


def refine_patterns(gray, corners, bits_list, offsets=COARSE_OFFSETS, passes=2, samples=9, span=0.5,
                    max_move_modules=1.0):
    """Corners of markers (M, 4, 2) px refined on their known patterns ``bits_list`` (module docstring),
    all in one batch, started from ``corners`` (OpenCV's: the edge lines of refine.py can skew a small
    marker's quad by a module, which the coarse step's parallel side shifts do not undo). Returns
    (corners (M, 4, 2), ok (M,)); a marker whose fit failed or ended more than ``max_move_modules``
    from its coarse outline (not converged) keeps its input corners and ok False."""
    corners = np.asarray(corners, dtype=float).reshape(-1, 4, 2)
    M = len(corners)
    if M == 0:
        return corners, np.zeros(0, dtype=bool)
    n = int(bits_list[0].shape[0])
    val = np.stack([_coarse_values(np.ascontiguousarray(b, dtype=np.int8).tobytes(), n) for b in bits_list])
    H0 = _homographies(corners, n)
    good = np.isfinite(H0).all(axis=(1, 2))
    out, ok = corners.copy(), np.zeros(M, dtype=bool)
    if not good.any():
        return out, ok
    idx = np.flatnonzero(good)
    outline = coarse_sides(gray, H0[idx], val[idx], n, tuple(offsets))
    m, axis, pol, mask = _stacked_edges([bits_list[i] for i in idx], n)
    H1 = _homographies(outline, n)
    fine_ok = np.isfinite(H1).all(axis=(1, 2))
    H1 = np.where(fine_ok[:, None, None], H1, np.eye(3))
    H, fitted = fine_fit(gray, H1, m, axis, pol, mask, n, passes, samples, span)
    new = _apply(H, np.broadcast_to(MARKER_CORNERS * n, (len(idx), 4, 2)))
    module = np.sqrt(((outline - outline[:, [1, 2, 3, 0]]) ** 2).sum(axis=-1)).mean(axis=1) / n
    with np.errstate(invalid="ignore"):
        converged = fine_ok & fitted & np.isfinite(new).all(axis=(1, 2)) & (
            np.abs(new - outline).max(axis=(1, 2)) <= max_move_modules * module)
    out[idx[converged]] = new[converged]
    ok[idx[converged]] = True
    return out, ok


def refine_pattern(gray, corners, bits, **kwargs):
    """``refine_patterns`` of one marker: its corners (4, 2), or None when the fit failed."""
    out, ok = refine_patterns(gray, np.asarray(corners, dtype=float).reshape(1, 4, 2), [bits], **kwargs)
    return out[0] if ok[0] else None
