"""Camera image synthesis: the lab seen by one robot's camera (no ROS).

API (stable, used by agv_aruco's tests and benchmarks)::

    renderer = CameraRenderer(hardware, scenario, params=RenderParams())
    image = renderer.render(T_map_camera, robots, rng=None)      # (H, W) uint8, mono
    image = renderer.render_from_pose(pose2d, theta_p, robots, rng=None)

- ``hardware``: ``agv_common.config.RobotHardware`` (camera K, D, size; device geometry of every
  robot; ``hardware_by_robot={id: RobotHardware}`` overrides it for single robots).
- ``scenario``: ``agv_common.config.Scenario`` (the diamonds on the wall), or None for none.
- ``wall_markers``: optional free-standing DICT_5X5_1000 markers ``(id, T_map_marker 4x4, side_m)``
  (OpenCV marker frame: z out of the face), each with a one-module white quiet zone (for tests).
- ``wall_images``: optional free-standing square bitmaps ``(image uint8 0..255, T_map_image 4x4,
  side_m)`` (image top along +y of its frame, z out of the face), e.g. a calibration checkerboard.
- ``T_map_camera``: 4x4 pose of the optical frame (z forward, x right, y down) in map;
  ``camera_pose_in_map(pose2d, theta_p, hardware)`` builds it from the robot's base pose and
  platform angle (``T_map_base @ device.T_base_camera``).
- ``robots``: the OTHER robots as ``(robot_id, (x, y, theta) in map [m, m, rad], theta_p [rad])``.
- ``rng``: ``numpy.random.Generator`` for sensor noise and random brightness; ``None`` renders
  the exact, noise-free image (deterministic; optical blur still applies if configured).

Method: painter's algorithm, far to near: the diamonds on the wall first, then every robot
(body cylinder, hexagon column with its six marker faces, cube with its four) sorted by
distance. Per robot the polygons of a convex part never overlap once back faces are culled,
and parts are stacked upwards, so the order is exact for a camera above the other robots' body
tops (every robot has the same hardware). Marker bitmaps (agv_common.textures) are warped onto
their faces with the homography of their four corners projected by ``cv2.projectPoints``
(exact perspective for a distortion-free camera, the D435 colour stream's default; with lens
distortion each face is cut into ``distortion_tiles``^2 tiles, each with its own homography), into a
small image region only, up to ``supersample`` times finer (within ``supersample_budget_px``)
and then averaged over each pixel's area (as a camera pixel integrates light). Each texture is
area-resampled to one texel per fine pixel in each direction (``_Texture.sized``): no aliasing,
and the bilinear samples then integrate the texture exactly, so an edge lands where its pixel
area puts it at any sub-pixel phase (0.01 px; a pyramid level 1-1.41 texels per fine pixel left
up to 0.05 px). Gray bodies are filled as the silhouettes of convex prisms.
"""
import math
from collections import OrderedDict

import cv2
import numpy as np

from agv_common import device, textures
from agv_common.transforms import T_from_pose2d, inv_T

from agv_sim.params import RenderParams


def camera_pose_in_map(pose2d, theta_p_rad, hardware):
    """T_map_camera = T_map_base(pose2d) @ T_base_camera(theta_p) (SPEC Sec. 1 camera chain)."""
    return T_from_pose2d(pose2d) @ device.T_base_camera(theta_p_rad, hardware)


class _Texture:
    """A square bitmap covering ``side_m`` on its face, resampled to the size it is drawn at.

    ``levels`` is a pyramid (finest first, ``level_ratio`` apart) to resample from cheaply;
    ``sized`` returns the bitmap area-resampled to (columns, rows) texels, on a geometric grid of
    sizes ``size_step`` apart, the last ``cache_size`` of them kept.
    """

    def __init__(self, image, side_m, level_ratio, size_step, cache_size, min_px=8):
        self.side_m = float(side_m)
        self.mean_gray = float(image.mean())
        self.levels = [image]
        while int(self.levels[-1].shape[0] / level_ratio) >= min_px:
            n = int(self.levels[-1].shape[0] / level_ratio)
            self.levels.append(cv2.resize(image, (n, n), interpolation=cv2.INTER_AREA))
        self._log_step = math.log(size_step)
        self._cache_size = int(cache_size)
        self._cache = OrderedDict()

    def _grid(self, texels):
        """``texels`` rounded to the geometric size grid, at most the finest level, at least 2."""
        n = math.exp(round(math.log(max(texels, 2.0)) / self._log_step) * self._log_step)
        return int(min(max(round(n), 2), self.levels[0].shape[0]))

    def sized(self, columns, rows):
        """The bitmap area-averaged to about ``columns`` x ``rows`` texels (never upsampled).

        A face drawn with one texel per (fine) pixel in each direction has exact edges: bilinear
        samples of a texture whose texel pitch equals the sample pitch sum to the texture's
        integral at any sub-pixel phase (its tent kernel is a partition of unity on that grid),
        so an edge lands where its pixel-area integral puts it. A pyramid level chosen by
        rounding is off by up to the level ratio and leaves up to ~0.05 px of phase-dependent
        edge error (2x supersampling); a finer texture than the fine grid is no better."""
        key = (self._grid(columns), self._grid(rows))
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        if key[0] == key[1] == self.levels[0].shape[0]:
            tex = self.levels[0]
        else:
            source = self.levels[0]
            for level in self.levels:
                if level.shape[0] >= max(key):
                    source = level
            tex = cv2.resize(source, key, interpolation=cv2.INTER_AREA)
        self._cache[key] = tex
        while len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return tex


def _clip_near(points_cam, near_m):
    """Sutherland-Hodgman clip of a convex 3D polygon (N, 3) to z >= near_m."""
    out = []
    n = len(points_cam)
    for i in range(n):
        a, b = points_cam[i], points_cam[(i + 1) % n]
        a_in, b_in = a[2] >= near_m, b[2] >= near_m
        if a_in:
            out.append(a)
        if a_in != b_in:
            s = (near_m - a[2]) / (b[2] - a[2])
            out.append(a + s * (b - a))
    return np.array(out) if len(out) >= 3 else None


def _prism(n_sides, apothem_m, z0_m, z1_m, first_normal_yaw):
    """Side quads and top polygon of a regular prism about the z axis (part frame)."""
    r = apothem_m / math.cos(math.pi / n_sides)
    yaws = first_normal_yaw + 2.0 * math.pi * np.arange(n_sides) / n_sides
    half = math.pi / n_sides
    corners = [(r * math.cos(a - half), r * math.sin(a - half), r * math.cos(a + half), r * math.sin(a + half))
               for a in yaws]
    sides = [np.array([[x0, y0, z1_m], [x1, y1, z1_m], [x1, y1, z0_m], [x0, y0, z0_m]])
             for x0, y0, x1, y1 in corners]
    top = np.array([[c[0], c[1], z1_m] for c in corners])
    return sides, top


class _RobotModel:
    """Polygons of one robot, in base_link (body, hexagon) or platform_link (cube)."""

    def __init__(self, robot_id, hardware, params, marker_textures):
        self.hardware = hardware
        hexa, cube = hardware.hexagon, hardware.cube
        self.body_sides, self.body_top = _prism(params.body_facets, hardware.body_radius_m, 0.0,
                                                hardware.body_height_m, 0.0)
        ax, ay = hardware.axis_xy_m
        offset = np.array([ax, ay, 0.0])
        sides, top = _prism(device.HEXAGON_FACES, hexa.apothem_m, hardware.body_height_m,
                            hardware.platform_z_m, math.pi)
        self.hex_sides = [s + offset for s in sides]
        self.hex_top = top + offset
        cube_top_z = cube.center_z_m + cube.face_height_m / 2.0 - hardware.platform_z_m
        self.cube_sides, self.cube_top = _prism(device.CUBE_FACES, cube.apothem_m, 0.0, cube_top_z, math.pi)
        top_z = hardware.platform_z_m + cube_top_z
        reach = max(hardware.body_radius_m, math.hypot(ax, ay) + hexa.apothem_m / math.cos(math.pi / 6.0))
        self.bound_centre = np.array([0.0, 0.0, top_z / 2.0])
        self.bound_radius = math.hypot(reach, top_z / 2.0)
        self.faces = []
        for face in device.device_faces(robot_id, hardware):
            part = hexa if face.part == device.HEXAGON else cube
            n = device.HEXAGON_FACES if face.part == device.HEXAGON else device.CUBE_FACES
            width = 2.0 * part.apothem_m * math.tan(math.pi / n)
            h_w, h_h = width / 2.0, part.face_height_m / 2.0
            quad = np.array([[-h_w, h_h, 0.0], [h_w, h_h, 0.0], [h_w, -h_h, 0.0], [-h_w, -h_h, 0.0]])
            key = (face.marker_id, round(face.marker_size_m, 6), round(min(width, part.face_height_m), 6))
            if key not in marker_textures:
                marker_textures[key] = _marker_face_texture(face.marker_id, face.marker_size_m,
                                                            min(width, part.face_height_m), params)
            self.faces.append((face, quad, marker_textures[key]))


_DICTIONARY = textures.dictionary("DICT_5X5_1000")


def _levels(image, params):
    """Map the bitmap's 0/255 to the printed black and white levels."""
    scale = (params.white_level - params.black_level) / 255.0
    return cv2.convertScaleAbs(image, alpha=scale, beta=params.black_level)


def _marker_face_texture(marker_id, marker_size_m, face_side_m, params):
    """The marker with as much white quiet zone as fits on its face (whole texels)."""
    image, _ = textures.marker_texture(_DICTIONARY, marker_id, params.texture_px_per_module, quiet_modules=0)
    n = image.shape[0]
    pad = int(math.floor((face_side_m - marker_size_m) / 2.0 / (marker_size_m / n)))
    pad = max(pad, 0)
    image = cv2.copyMakeBorder(image, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255)
    return _Texture(_levels(image, params), marker_size_m * (n + 2.0 * pad) / n, *_texture_args(params))


class CameraRenderer:
    """Renders the camera image of one robot (see the module docstring for the API)."""

    def __init__(self, hardware, scenario=None, params=None, hardware_by_robot=None, wall_markers=(), wall_images=()):
        self.params = params or RenderParams()
        self.hardware = hardware
        self.camera = hardware.camera
        self.size = (hardware.camera.width_px, hardware.camera.height_px)
        self.K, self.D = device.camera_matrix(hardware.camera)
        self._distorted = bool(np.any(self.D != 0.0))
        self._hardware_by_robot = dict(hardware_by_robot or {})
        self._marker_textures = {}
        self._robot_models = {}
        self._landmarks = (self._make_landmarks(scenario) + self._make_wall_markers(wall_markers)
                           + self._make_wall_images(wall_images))
        self._noise = None
        self._planes = _frustum_planes(self.camera, self.params.cull_margin_frac)

    # ------------------------------------------------------------------ set-up

    def _make_landmarks(self, scenario):
        if scenario is None:
            return []
        lms = scenario.landmarks
        dictionary = textures.dictionary(lms.dictionary)
        out = []
        for lm in lms.items:
            image, side_m = textures.diamond_texture(dictionary, lm.marker_ids, lms.square_length_m,
                                                     lms.marker_length_m, self.params.diamond_px_per_square)
            texture = _Texture(_levels(image, self.params), side_m, *_texture_args(self.params))
            out.append((device.T_map_landmark(lm), texture, lm.id))
        return out

    def _make_wall_markers(self, wall_markers):
        """Free-standing markers ``(marker_id, T_map_marker, size_m)`` with a one-module quiet zone."""
        out = []
        for marker_id, T_map_marker, size_m in wall_markers:
            image, scale = textures.marker_texture(_DICTIONARY, int(marker_id), self.params.texture_px_per_module)
            texture = _Texture(_levels(image, self.params), size_m * scale, *_texture_args(self.params))
            out.append((np.asarray(T_map_marker, dtype=float), texture, None))
        return out

    def _make_wall_images(self, wall_images):
        """Free-standing square bitmaps ``(image, T_map_image, side_m)`` in printed black/white."""
        return [(np.asarray(T, dtype=float), _Texture(_levels(np.asarray(image, dtype=np.uint8), self.params),
                                                      side_m, *_texture_args(self.params)), None)
                for image, T, side_m in wall_images]

    def _robot_model(self, robot_id):
        if robot_id not in self._robot_models:
            hw = self._hardware_by_robot.get(robot_id, self.hardware)
            self._robot_models[robot_id] = _RobotModel(robot_id, hw, self.params, self._marker_textures)
        return self._robot_models[robot_id]

    # ------------------------------------------------------------------ drawing primitives

    def _project(self, points_cam):
        pts, _ = cv2.projectPoints(np.ascontiguousarray(points_cam, dtype=np.float64), np.zeros(3), np.zeros(3),
                                   self.K, self.D)
        return pts.reshape(-1, 2)

    def _fill(self, image, poly_cam, gray):
        """Flat polygon (convex, camera frame), back faces culled by the caller."""
        clipped = _clip_near(poly_cam, self.params.near_plane_m)
        if clipped is None:
            return
        px = self._project(clipped)
        if not _overlaps(px, self.size):
            return
        fixed = np.round(px * 16.0).astype(np.int32)   # 4 fractional bits
        cv2.fillConvexPoly(image, fixed, int(gray), lineType=cv2.LINE_AA, shift=4)

    def _warp(self, image, texture, corners_cam):
        """Warp a texture onto the quad with camera-frame corners TL, TR, BR, BL."""
        if np.any(corners_cam[:, 2] < self.params.near_plane_m):
            return False
        return self._warp_textured(image, texture, corners_cam, self._project(corners_cam))

    def _fill_px(self, image, px, gray):
        if _overlaps(px, self.size):
            cv2.fillConvexPoly(image, np.round(px * 16.0).astype(np.int32), int(gray), lineType=cv2.LINE_AA, shift=4)

    def _warp_px(self, image, texture, px, tiles=None):
        """Warp a texture onto the image quad ``px`` (4, 2): TL, TR, BR, BL.

        ``tiles``: optional g x g grid of the quad's projected points (g+1, g+1, 2); each tile of
        the texture is then mapped by the homography of its own four corners (lens distortion),
        all into one fine buffer that is averaged down once (no seams).
        """
        w, h = self.size
        x0, y0 = int(max(math.floor(px[:, 0].min()) - 1, 0)), int(max(math.floor(px[:, 1].min()) - 1, 0))
        x1, y1 = int(min(math.ceil(px[:, 0].max()) + 2, w)), int(min(math.ceil(px[:, 1].max()) + 2, h))
        if x1 <= x0 or y1 <= y0:
            return False
        s = _supersample_factor((x1 - x0) * (y1 - y0), self.params)
        columns, rows = _on_screen_sides(px if tiles is None else tiles)
        k = s * self.params.mip_oversample
        tex = texture.sized(k * columns, k * rows)
        roi = image[y0:y1, x0:x1]
        # nearest-neighbour up then area down by the same integer factor is the identity on what
        # is already drawn; the new face is integrated over each pixel's area (a camera's pixel)
        fine = cv2.resize(roi, None, fx=s, fy=s, interpolation=cv2.INTER_NEAREST) if s > 1 else roi.copy()
        origin = np.array([x0, y0])
        if tiles is None:
            self._warp_tile(fine, tex, px, origin, s, (0, 0, 1))
        else:
            g = tiles.shape[0] - 1
            for j in range(g):
                for i in range(g):
                    quad = np.array([tiles[j, i], tiles[j, i + 1], tiles[j + 1, i + 1], tiles[j + 1, i]])
                    self._warp_tile(fine, tex, quad, origin, s, (i, j, g))
        image[y0:y1, x0:x1] = cv2.resize(fine, (x1 - x0, y1 - y0), interpolation=cv2.INTER_AREA) if s > 1 else fine
        return True

    @staticmethod
    def _warp_tile(fine, tex, px, origin, s, tile):
        """Tile (i, j) of a g x g grid of texture ``tex`` onto image quad ``px`` in the fine buffer."""
        i, j, g = tile
        n_v, n_u = tex.shape[:2]
        # the tile's edges in texture edge coordinates, and the texels cut out for it (one texel
        # of overlap so that neighbouring tiles leave no gap in the fine buffer)
        u0, u1, v0, v1 = i * n_u / g, (i + 1) * n_u / g, j * n_v / g, (j + 1) * n_v / g
        m = 1 if g > 1 else 0
        c0, c1 = max(int(math.floor(u0)) - m, 0), min(int(math.ceil(u1)) + m, n_u)
        r0, r1 = max(int(math.floor(v0)) - m, 0), min(int(math.ceil(v1)) + m, n_v)
        # OpenCV's warps address pixel centres at integers (edge coordinate e is e - 0.5), and
        # pixel u of the image is (u + 0.5) * s - 0.5 of the s-times finer grid.
        src = np.array([[u0 - c0, v0 - r0], [u1 - c0, v0 - r0], [u1 - c0, v1 - r0], [u0 - c0, v1 - r0]],
                       dtype=np.float32) - 0.5
        dst = ((px - origin + 0.5) * s - 0.5).astype(np.float32)
        H = cv2.getPerspectiveTransform(src, dst)
        part = tex if g == 1 else np.ascontiguousarray(tex[r0:r1, c0:c1])
        cv2.warpPerspective(part, H, (fine.shape[1], fine.shape[0]), dst=fine, flags=cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_TRANSPARENT)

    def _warp_textured(self, image, texture, corners_cam, px):
        """The texture on the 3D quad ``corners_cam`` (TL, TR, BR, BL) whose projection is ``px``.

        A distortion-free camera maps the plane by one homography (exact); with lens distortion
        the quad is cut into distortion_tiles^2 tiles, each mapped by the homography of its own
        four projected corners."""
        if not self._distorted:
            return self._warp_px(image, texture, px)
        g = self.params.distortion_tiles
        a = np.linspace(0.0, 1.0, g + 1)
        top = corners_cam[0][None, :] + a[:, None] * (corners_cam[1] - corners_cam[0])[None, :]
        bottom = corners_cam[3][None, :] + a[:, None] * (corners_cam[2] - corners_cam[3])[None, :]
        grid = top[None, :, :] + a[:, None, None] * (bottom - top)[None, :, :]      # [row, column, xyz]
        pts = self._project(grid.reshape(-1, 3)).reshape(g + 1, g + 1, 2)
        outline = np.vstack([pts[0, :], pts[:, -1], pts[-1, :], pts[:, 0]])
        bbox = np.array([outline.min(axis=0), [outline[:, 0].max(), outline[:, 1].min()],
                         outline.max(axis=0), [outline[:, 0].min(), outline[:, 1].max()]])
        return self._warp_px(image, texture, bbox, pts) if g > 1 else self._warp_px(image, texture, px)

    def _faces_camera(self, T_cam_part, normal_part, centre_part):
        """True when a face (normal and centre in its part's frame) is turned towards the camera."""
        n = T_cam_part[:3, :3] @ normal_part
        c = T_cam_part[:3, :3] @ centre_part + T_cam_part[:3, 3]
        dist = np.linalg.norm(c)
        return dist > 0.0 and -float(n @ c) / dist > self.params.min_view_cos

    # ------------------------------------------------------------------ scene parts

    def _draw_landmarks(self, image, T_cam_map, drawn, hidden_landmarks):
        shown = [lm for lm in self._landmarks if lm[2] is None or lm[2] not in hidden_landmarks]
        order = sorted(shown, key=lambda lm: -np.linalg.norm((T_cam_map @ lm[0])[:3, 3]))
        for T_map_lm, texture, _ in order:
            T_cam_lm = T_cam_map @ T_map_lm
            if not self._visible(T_cam_lm[:3, 3], texture.side_m / math.sqrt(2.0)):
                continue
            if not self._faces_camera(T_cam_lm, np.array([0.0, 0.0, 1.0]), np.zeros(3)):
                continue
            corners = _apply(T_cam_lm, textures.texture_corners_local(texture.side_m))
            if self._warp(image, texture, corners):
                drawn.append(("landmark", T_map_lm))

    def _draw_prism(self, image, T_cam_part, sides, top, gray):
        """A convex prism of one gray: its silhouette, or its visible facets when it is cut by the
        near plane."""
        vertices = _apply(T_cam_part, np.vstack([top, sides[0][2:3], np.array([q[3] for q in sides])]))
        if vertices[:, 2].min() >= self.params.near_plane_m:
            px = self._project(vertices)
            if _overlaps(px, self.size):
                hull = cv2.convexHull(np.round(px * 16.0).astype(np.int32))
                cv2.fillConvexPoly(image, hull, int(gray), lineType=cv2.LINE_AA, shift=4)
            return
        for quad in sides:
            centre = quad.mean(axis=0)
            normal = np.array([centre[0], centre[1], 0.0])
            if self._faces_camera(T_cam_part, normal / np.linalg.norm(normal), centre):
                self._fill(image, _apply(T_cam_part, quad), gray)
        if self._faces_camera(T_cam_part, np.array([0.0, 0.0, 1.0]), top.mean(axis=0)):
            self._fill(image, _apply(T_cam_part, top), gray)

    def _draw_faces(self, image, T_cam_part, faces, drawn):
        """White face, then its marker; a marker too small to resolve is drawn as its mean gray."""
        p = self.params
        for face, quad, texture in faces:
            T_cam_face = T_cam_part @ face.T_part_face
            if not self._faces_camera(T_cam_face, np.array([0.0, 0.0, 1.0]), np.zeros(3)):
                continue
            points = _apply(T_cam_face, np.vstack([quad, textures.texture_corners_local(texture.side_m)]))
            if points[:, 2].min() < p.near_plane_m:
                self._fill(image, points[:4], p.white_level)
                continue
            px = self._project(points)
            if not _overlaps(px, self.size):
                continue
            self._fill_px(image, px[:4], p.white_level)
            if max(np.linalg.norm(px[5] - px[4]), np.linalg.norm(px[7] - px[4])) < p.min_texture_px:
                self._fill_px(image, px[4:], texture.mean_gray)
            elif self._warp_textured(image, texture, points[4:], px[4:]):
                drawn.append(face.marker_id)

    def _visible(self, centre_cam, radius_m):
        """False when a bounding sphere lies entirely outside the (widened) view frustum."""
        if centre_cam[2] + radius_m < self.params.near_plane_m:
            return False
        return bool(np.all(self._planes @ centre_cam >= -radius_m))

    def _draw_robot(self, image, T_cam_map, robot_id, pose2d, theta_p, drawn):
        model = self._robot_model(robot_id)
        p = self.params
        T_cam_base = T_cam_map @ T_from_pose2d(pose2d)
        if not self._visible(T_cam_base[:3, :3] @ model.bound_centre + T_cam_base[:3, 3], model.bound_radius):
            return
        T_cam_platform = T_cam_base @ device.T_base_platform(theta_p, model.hardware)
        self._draw_prism(image, T_cam_base, model.body_sides, model.body_top, p.body_gray)
        self._draw_prism(image, T_cam_base, model.hex_sides, model.hex_top, p.device_gray)
        self._draw_faces(image, T_cam_base, [f for f in model.faces if f[0].part == device.HEXAGON], drawn)
        self._draw_prism(image, T_cam_platform, model.cube_sides, model.cube_top, p.device_gray)
        self._draw_faces(image, T_cam_platform, [f for f in model.faces if f[0].part == device.CUBE], drawn)

    # ------------------------------------------------------------------ noise

    def _noise_bank(self, rng):
        if self._noise is None:
            w, h = self.size
            m = self.params.noise_bank_margin_px
            noise = rng.normal(0.0, self.params.noise_std_gray, size=(h + m, w + m))
            noise = np.clip(np.round(noise), -255, 255)
            self._noise = (np.clip(noise, 0, 255).astype(np.uint8), np.clip(-noise, 0, 255).astype(np.uint8))
        return self._noise

    def _apply_sensor(self, image, rng):
        p = self.params
        if p.blur_sigma_px > 0.0:
            image = cv2.GaussianBlur(image, (0, 0), p.blur_sigma_px)
        if rng is None:
            return image
        gain = rng.uniform(*p.brightness_gain_range)
        offset = rng.uniform(*p.brightness_offset_range)
        image = cv2.convertScaleAbs(image, alpha=gain, beta=offset)
        if p.noise_std_gray > 0.0:
            pos, neg = self._noise_bank(rng)
            w, h = self.size
            dy, dx = (int(v) for v in rng.integers(0, p.noise_bank_margin_px + 1, size=2))
            image = cv2.add(image, pos[dy:dy + h, dx:dx + w])
            image = cv2.subtract(image, neg[dy:dy + h, dx:dx + w])
        return image

    # ------------------------------------------------------------------ public

    def render(self, T_map_camera, robots, rng=None, drawn=None, hidden_landmarks=()):
        """Image (H, W) uint8 seen from ``T_map_camera`` with the other ``robots`` in view.

        ``drawn``: optional list that receives the marker IDs (and landmark entries) actually
        warped into the image (before occlusion by nearer bodies), for tests and debugging.
        ``hidden_landmarks``: scenario landmark ids not drawn (covered; agv_sim.occlusion).
        """
        w, h = self.size
        image = np.full((h, w), self.params.background_gray, dtype=np.uint8)
        drawn = [] if drawn is None else drawn
        T_cam_map = inv_T(np.asarray(T_map_camera, dtype=float))
        self._draw_landmarks(image, T_cam_map, drawn, frozenset(hidden_landmarks))
        cam_xy = np.asarray(T_map_camera)[:2, 3]
        far_first = sorted(robots, key=lambda r: -math.hypot(r[1][0] - cam_xy[0], r[1][1] - cam_xy[1]))
        for robot_id, pose2d, theta_p in far_first:
            self._draw_robot(image, T_cam_map, int(robot_id), tuple(float(v) for v in pose2d), float(theta_p),
                             drawn)
        return self._apply_sensor(image, rng)

    def render_from_pose(self, pose2d, theta_p_rad, robots, rng=None, drawn=None, hidden_landmarks=()):
        """Render from the observer's base pose in map and its platform angle."""
        return self.render(camera_pose_in_map(pose2d, theta_p_rad, self.hardware), robots, rng, drawn,
                           hidden_landmarks)


def _frustum_planes(camera, margin_frac):
    """Inward unit normals (4, 3) of the side planes of the camera's view, the image widened by
    ``margin_frac`` on every side (distortion, and objects partly in view)."""
    w, h = camera.width_px, camera.height_px
    u0, u1 = -margin_frac * w, (1.0 + margin_frac) * w
    v0, v1 = -margin_frac * h, (1.0 + margin_frac) * h
    a = [(u0 - camera.cx_px) / camera.fx_px, (u1 - camera.cx_px) / camera.fx_px]
    b = [(v0 - camera.cy_px) / camera.fy_px, (v1 - camera.cy_px) / camera.fy_px]
    planes = np.array([[1.0, 0.0, -a[0]], [-1.0, 0.0, a[1]], [0.0, 1.0, -b[0]], [0.0, -1.0, b[1]]])
    return planes / np.linalg.norm(planes, axis=1, keepdims=True)


def _texture_args(params):
    return params.mip_level_ratio, params.mip_size_step, params.mip_cache_size


def _on_screen_sides(quad):
    """(width, height) in px of a texture drawn on image quad ``quad`` (4, 2) TL, TR, BR, BL, or
    on a grid (g+1, g+1, 2) of its points: the longer of its top/bottom and left/right outlines."""
    if quad.ndim == 2:
        (x0, y0), (x1, y1), (x2, y2), (x3, y3) = quad.tolist()
        width = max(math.hypot(x1 - x0, y1 - y0), math.hypot(x2 - x3, y2 - y3))
        height = max(math.hypot(x3 - x0, y3 - y0), math.hypot(x2 - x1, y2 - y1))
    else:
        length = lambda line: float(np.hypot(*np.diff(line, axis=0).T).sum())
        width = max(length(quad[0, :]), length(quad[-1, :]))
        height = max(length(quad[:, 0]), length(quad[:, -1]))
    return max(width, 1.0), max(height, 1.0)


def _supersample_factor(roi_px, params):
    """Finest factor <= ``supersample`` whose fine region stays within ``supersample_budget_px``
    (large faces need it least: their edges span many pixels)."""
    return int(max(1, min(params.supersample, math.floor(math.sqrt(params.supersample_budget_px / max(roi_px, 1))))))


def _apply(T, points):
    return points @ T[:3, :3].T + T[:3, 3]


def _overlaps(px, size):
    w, h = size
    return px[:, 0].max() >= 0 and px[:, 1].max() >= 0 and px[:, 0].min() < w and px[:, 1].min() < h
