"""The bitmaps decode to the IDs they claim, with the corner order the vision code relies on."""
import cv2
import numpy as np

from agv_common import textures


def test_marker_texture_decodes():
    d = textures.dictionary("DICT_5X5_1000")
    image, scale = textures.marker_texture(d, 17)
    assert scale > 1.0
    image = cv2.copyMakeBorder(image, 20, 20, 20, 20, cv2.BORDER_CONSTANT, value=255)
    corners, ids, _ = cv2.aruco.ArucoDetector(d).detectMarkers(image)
    assert ids is not None and ids.ravel().tolist() == [17]
    tl = corners[0].reshape(4, 2)[0]
    assert tl[0] < image.shape[1] / 2 and tl[1] < image.shape[0] / 2    # first corner is top-left


def test_diamond_texture_order():
    d = textures.dictionary("DICT_5X5_1000")
    image, side_m = textures.diamond_texture(d, [504, 505, 506, 507], 0.12, 0.08, px_per_square=100)
    assert side_m > 0.36
    board = cv2.aruco.CharucoBoard((3, 3), 0.12, 0.08, d)
    corners, ids, _, _ = cv2.aruco.CharucoDetector(board).detectDiamonds(image)
    assert ids is not None and ids.reshape(-1).tolist() == [504, 505, 506, 507]
    pts = np.asarray(corners).reshape(4, 2)
    m_per_px = side_m / image.shape[0]
    local = np.column_stack([(pts[:, 0] - image.shape[1] / 2) * m_per_px, (image.shape[0] / 2 - pts[:, 1]) * m_per_px])
    expected = np.array([[-0.06, 0.06], [0.06, 0.06], [0.06, -0.06], [-0.06, -0.06]])
    assert np.allclose(local, expected, atol=0.003)
