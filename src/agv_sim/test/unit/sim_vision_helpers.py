"""Pose recovery from rendered frames for the renderer's tests (cv2.aruco detection + solvePnP).

OpenCV 4.10's own corner refinements leave 0.1-0.3 px of bias on small markers (and its diamond
detector a further ~0.5 px shift, opencv/opencv#28380), more than a 5 mm / 1 m budget allows.
The tests therefore refine the detected marker corners by fitting straight lines to the marker's
four outer edges (sub-pixel 50 % crossings along each edge's normal) and intersecting them, and
the diamond's inner corners with cv2.cornerSubPix.
"""
import cv2
import numpy as np

from agv_common import device, textures


def rotation_error_deg(R_a, R_b):
    cos = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


def aruco_detector(dictionary_name="DICT_5X5_1000"):
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    return cv2.aruco.ArucoDetector(textures.dictionary(dictionary_name), params)


def refine_quad(image, corners, modules=7, inside_modules=0.5, min_inside_px=1.8, outside_px=2.0,
                corner_margin_px=2.0, level_px=0.3, step_px=0.05):
    """Marker corners (4, 2) from lines fitted to its outer edges (dark inside, bright outside).

    Along each edge's normal, at one point per pixel of the edge's length (none closer than
    ``corner_margin_px`` to a corner, where the other edge's transition begins), a profile of
    bilinear samples ``step_px`` apart runs ``inside_modules`` into the black border (its middle,
    as far as possible from the data bits) and ``outside_px`` into the white quiet zone (a device
    face has only 0.39 module of white beside its marker). Each end must lie beyond the whole
    transition (a pixel's width plus the bilinear sampling: +-1.5 px) plus ``level_px``, hence
    ``min_inside_px`` and ``outside_px``; reaching further picks up the next edge (a profile
    0.8 module deep read the data bits' transition: up to 0.16 px of content-dependent bias).
    The black and white levels are the medians of the profiles' last ``level_px`` at either end
    over the whole edge (one flat level per edge, as printed and lit). The edge lies where the
    dark length (the integral of the normalised darkness) ends: exact for an area-sampled step
    edge at any blur and any sub-pixel phase. (A least-squares shift of each profile against the
    edge's mean shape has 0.7 times its noise but is phase-dependent: 0.08 px of slope error on a
    marker turned 0.5 rad, whose near-horizontal edges drift through the pixel phases.)
    """
    q = np.asarray(corners, dtype=float).reshape(4, 2)
    centre = q.mean(axis=0)
    module = np.mean([np.linalg.norm(q[(k + 1) % 4] - q[k]) for k in range(4)]) / modules
    offsets = np.arange(-max(inside_modules * module, min_inside_px), outside_px + 1e-9, step_px)
    ends = max(int(round(level_px / step_px)), 1)
    image_f = image.astype(np.float32)
    lines = []
    for k in range(4):
        a, b = q[k], q[(k + 1) % 4]
        length = np.linalg.norm(b - a)
        d = (b - a) / length
        n = np.array([-d[1], d[0]])
        if np.dot(n, (a + b) / 2.0 - centre) < 0:
            n = -n
        along = np.linspace(corner_margin_px, length - corner_margin_px, max(int(length - 2 * corner_margin_px), 4))
        base = a[None, :] + along[:, None] * d[None, :]
        pts = (base[:, None, :] + offsets[None, :, None] * n[None, None, :]).astype(np.float32)
        profiles = cv2.remap(image_f, pts[..., 0], pts[..., 1], cv2.INTER_LINEAR).astype(np.float64)
        dark, bright = np.median(profiles[:, :ends]), np.median(profiles[:, -ends:])
        if bright - dark < 10.0:
            raise ValueError("no contrast across marker edge %d" % k)
        darkness = (bright - profiles) / (bright - dark)
        o = offsets[0] + np.trapz(darkness, offsets, axis=1)
        edge = base + o[:, None] * n[None, :]
        mean = edge.mean(axis=0)
        lines.append((mean, np.linalg.svd(edge - mean)[2][0]))
    out = []
    for k in range(4):
        (p1, d1), (p2, d2) = lines[(k - 1) % 4], lines[k]
        t = np.linalg.solve(np.column_stack([d1, -d2]), p2 - p1)
        out.append(p1 + t[0] * d1)
    return np.array(out)


def area_sampled_marker(marker_id, top_left_px, module_px, shape, black=25.0, white=235.0, background=140.0):
    """An exact camera image (float, ``shape``) of a DICT_5X5_1000 marker seen face-on, axis-aligned,
    with a one-module white quiet zone on a uniform background: each pixel (u covers u - 0.5 ..
    u + 0.5) holds the area average of what it sees. ``top_left_px``: the marker's outer top-left
    corner (x, y); ``module_px``: the side of one module. Returns (image, corners TL, TR, BR, BL)."""
    bits = cv2.aruco.generateImageMarker(textures.dictionary("DICT_5X5_1000"), int(marker_id), 7, borderBits=1)
    cells = np.full((9, 9), white)
    cells[1:8, 1:8] = np.where(bits > 0, white, black)

    def overlap(start_px, n_px):      # (pixels, 9 cells): length of each pixel inside each cell
        edges = start_px - module_px + module_px * np.arange(10)
        u = np.arange(n_px, dtype=float)[:, None]
        return np.clip(np.minimum(u + 0.5, edges[None, 1:]) - np.maximum(u - 0.5, edges[None, :-1]), 0.0, None)

    cy, cx = overlap(top_left_px[1], shape[0]), overlap(top_left_px[0], shape[1])
    image = background + cy @ (cells - background) @ cx.T
    x0, y0 = top_left_px
    x1, y1 = x0 + 7 * module_px, y0 + 7 * module_px
    return image, np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def marker_poses(image, marker_id, size_m, K, D, detector=None):
    """Both IPPE solutions [(R, t), (R, t)] of marker ``marker_id`` in the camera frame, the one
    with the lower reprojection error first; None when the marker is not detected."""
    corners, ids, _ = (detector or aruco_detector()).detectMarkers(image)
    if ids is None or marker_id not in ids.ravel():
        return None
    c = corners[list(ids.ravel()).index(marker_id)]
    n, rvecs, tvecs, errors = cv2.solvePnPGeneric(device.marker_corners_local(size_m), refine_quad(image, c), K, D,
                                                  flags=cv2.SOLVEPNP_IPPE_SQUARE)
    order = np.argsort(np.ravel(errors))
    return [(cv2.Rodrigues(rvecs[i])[0], tvecs[i].ravel()) for i in order]


def marker_pose(image, marker_id, size_m, K, D, detector=None):
    """The IPPE solution with the lower reprojection error, or None."""
    poses = marker_poses(image, marker_id, size_m, K, D, detector)
    return None if poses is None else poses[0]


def diamond_marker_corners_local(landmark_set, marker_ids):
    """Corners (4, 3) of each marker of a diamond in the diamond's frame (centre, x right, y up).

    OpenCV's board frame has its origin at the board's top-left corner with y down.
    """
    d = textures.dictionary(landmark_set.dictionary)
    board = cv2.aruco.CharucoBoard((3, 3), landmark_set.square_length_m, landmark_set.marker_length_m, d,
                                   np.asarray(marker_ids, dtype=np.int32))
    half = 1.5 * landmark_set.square_length_m
    out = {}
    for corners, marker_id in zip(board.getObjPoints(), board.getIds().ravel()):
        c = np.asarray(corners, dtype=float).reshape(4, 3)
        out[int(marker_id)] = np.column_stack([c[:, 0] - half, half - c[:, 1], np.zeros(4)])
    return out


def diamond_pose(image, landmark, landmark_set, K, D):
    """(R, t) of a diamond landmark in the camera frame from its 4 inner and 16 marker corners."""
    d = textures.dictionary(landmark_set.dictionary)
    board = cv2.aruco.CharucoBoard((3, 3), landmark_set.square_length_m, landmark_set.marker_length_m, d)
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    detector = cv2.aruco.CharucoDetector(board, cv2.aruco.CharucoParameters(), params)
    corners, ids, marker_corners, marker_ids = detector.detectDiamonds(image)
    if ids is None:
        return None
    found = [i for i, ids4 in enumerate(ids) if list(ids4.ravel()) == list(landmark.marker_ids)]
    if not found:
        return None
    inner = corners[found[0]].reshape(-1, 1, 2).astype(np.float32).copy()
    cv2.cornerSubPix(image, inner, (3, 3), (-1, -1), (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-3))
    local = diamond_marker_corners_local(landmark_set, landmark.marker_ids)
    obj, img = [device.diamond_inner_corners_local(landmark_set)], [inner.reshape(4, 2)]
    for c, mid in zip(marker_corners, marker_ids.ravel()):
        if int(mid) in local:
            obj.append(local[int(mid)])
            img.append(refine_quad(image, c))
    ok, rvec, tvec = cv2.solvePnP(np.vstack(obj), np.vstack(img).astype(np.float64), K, D,
                                  flags=cv2.SOLVEPNP_ITERATIVE)
    return cv2.Rodrigues(rvec)[0], tvec.ravel()


def detected_ids(image, detector=None):
    _, ids, _ = (detector or aruco_detector()).detectMarkers(image)
    return set() if ids is None else {int(i) for i in ids.ravel()}
