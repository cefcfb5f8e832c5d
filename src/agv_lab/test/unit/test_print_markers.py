"""print_markers: the SVG sheets, rasterized here, show the right IDs at the right sizes."""
import os
import xml.etree.ElementTree as ET

import cv2
import numpy as np

from calibration_sim import HW, SCENARIO, script_main

from agv_common import device, textures

NS = "{http://www.w3.org/2000/svg}"
PX_PER_MM = 8.0
SIZE_BOUND_MM = 0.2          # a printed marker's side within 0.2 mm of its robot.yaml / scenario size


def _rasterize(path):
    """Gray image of the sheet's black rectangles at PX_PER_MM, and its size in mm."""
    root = ET.parse(path).getroot()
    _, _, w_mm, h_mm = (float(v) for v in root.get("viewBox").split())
    image = np.full((int(h_mm * PX_PER_MM), int(w_mm * PX_PER_MM)), 255, dtype=np.uint8)
    for group in root.iter(NS + "g"):
        if group.get("fill") != "black":
            continue
        for r in group.iter(NS + "rect"):
            x, y, w, h = (float(r.get(k)) * PX_PER_MM for k in ("x", "y", "width", "height"))
            image[int(round(y)):int(round(y + h)), int(round(x)):int(round(x + w))] = 0
    return image, (w_mm, h_mm), root


def _detected_sides_mm(image, dictionary_name):
    corners, ids, _ = cv2.aruco.ArucoDetector(textures.dictionary(dictionary_name)).detectMarkers(image)
    assert ids is not None
    return {int(i): float(np.mean([np.linalg.norm(c[0][k] - c[0][(k + 1) % 4]) for k in range(4)])) / PX_PER_MM
            for c, i in zip(corners, ids.ravel())}


def test_sheets_carry_every_marker_at_its_size(tmp_path):
    out = str(tmp_path / "sheets")
    assert script_main("print_markers")(["--out", out]) == 0
    for spec in SCENARIO.robots:
        path = os.path.join(out, "robot%d_device.svg" % spec.id)
        image, (w_mm, h_mm), root = _rasterize(path)
        assert (w_mm, h_mm) == (210.0, 297.0) and root.get("width") == "210.00mm"
        sides = _detected_sides_mm(image, "DICT_5X5_1000")
        faces = device.device_faces(spec.id, HW)
        assert set(sides) == {f.marker_id for f in faces}
        for f in faces:
            assert abs(sides[f.marker_id] - 1000.0 * f.marker_size_m) < SIZE_BOUND_MM
        text = ET.tostring(root, encoding="unicode")
        assert "ID %d" % faces[0].marker_id in text and "100 mm" in text
    lms = SCENARIO.landmarks
    for lm in lms.items:
        image, _, root = _rasterize(os.path.join(out, "landmark%d.svg" % lm.id))
        sides = _detected_sides_mm(image, lms.dictionary)
        assert set(sides) == set(lm.marker_ids)
        assert all(abs(s - 1000.0 * lms.marker_length_m) < SIZE_BOUND_MM for s in sides.values())
        board = cv2.aruco.CharucoBoard((3, 3), lms.square_length_m, lms.marker_length_m,
                                       textures.dictionary(lms.dictionary), np.asarray(lm.marker_ids, dtype=np.int32))
        detector = cv2.aruco.CharucoDetector(board)
        diamonds, diamond_ids, _, _ = detector.detectDiamonds(image)
        assert diamond_ids is not None and sorted(diamond_ids.ravel()) == sorted(lm.marker_ids)
        # the inner corners one square apart
        c = np.asarray(diamonds[0]).reshape(4, 2)
        assert abs(np.linalg.norm(c[1] - c[0]) / PX_PER_MM - 1000.0 * lms.square_length_m) < SIZE_BOUND_MM
