"""Image and camera_info decoding without cv_bridge, and every bad input the node must survive."""
import math
import re

import cv2
import numpy as np
import pytest

from agv_aruco.imaging import ImageError, camera_from_info, camera_model, check_image_size, decode_gray, encode_bgr


def test_mono8_with_row_padding():
    img = np.arange(12, dtype=np.uint8).reshape(3, 4)
    padded = np.zeros((3, 6), dtype=np.uint8)
    padded[:, :4] = img
    assert np.array_equal(decode_gray("mono8", 3, 4, 6, padded.tobytes()), img)


def test_bgr8_and_rgb8_give_the_same_grey():
    rng = np.random.default_rng(0)
    bgr = rng.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    rgb = bgr[:, :, ::-1].copy()
    g1 = decode_gray("bgr8", 5, 7, 21, bgr.tobytes())
    g2 = decode_gray("rgb8", 5, 7, 21, rgb.tobytes())
    assert np.array_equal(g1, g2)
    expected = np.round(0.114 * bgr[:, :, 0] + 0.587 * bgr[:, :, 1] + 0.299 * bgr[:, :, 2])
    assert np.max(np.abs(g1.astype(float) - expected)) <= 1.0


@pytest.mark.parametrize("encoding,h,w,step,size,text", [
    ("bgra8", 2, 2, 8, 16, "unsupported encoding"),
    ("16UC1", 2, 2, 4, 8, "unsupported encoding"),
    ("mono8", 2, 2, 2, 3, "expected height*step = 4"),
    ("bgr8", 2, 2, 6, 13, "expected height*step = 12"),
    ("bgr8", 2, 2, 4, 8, "bad image size"),
    ("mono8", 0, 2, 2, 0, "bad image size"),
])
def test_bad_images_raise_clear_errors(encoding, h, w, step, size, text):
    with pytest.raises(ImageError, match=re.escape(text)):
        decode_gray(encoding, h, w, step, bytes(size))


def test_encode_bgr_roundtrip():
    grey = np.random.default_rng(1).integers(0, 256, (4, 5), dtype=np.uint8)
    encoding, h, w, step, data = encode_bgr(grey)
    assert (encoding, h, w, step) == ("bgr8", 4, 5, 15)
    assert np.array_equal(decode_gray(encoding, h, w, step, data), grey)


def test_camera_model_good_and_bad():
    K, D = camera_model([615, 0, 320, 0, 615, 240, 0, 0, 1], [0, 0, 0, 0, 0])
    assert K[0, 0] == 615.0 and K[1, 2] == 240.0 and D.shape == (5,)
    assert camera_model([615, 0, 320, 0, 615, 240, 0, 0, 1], [])[1].shape == (5,)
    with pytest.raises(ImageError, match="no focal length"):
        camera_model([0.0] * 9, [0.0] * 5)
    with pytest.raises(ImageError, match="finite"):
        camera_model([615, 0, 320, 0, math.nan, 240, 0, 0, 1], [0] * 5)
    with pytest.raises(ImageError, match="finite"):
        camera_model([615, 0, 320, 0, 615, 240, 0, 0, 1], [0, math.nan, 0, 0, 0])
    with pytest.raises(ImageError, match="9 finite"):
        camera_model([615, 0, 320], [0] * 5)


def test_image_size_must_match_camera_info():
    check_image_size(640, 480, 640, 480)
    check_image_size(0, 0, 320, 240)                 # camera_info without a size: nothing to compare
    with pytest.raises(ImageError, match="320x240 but camera_info says 640x480"):
        check_image_size(640, 480, 320, 240)


K_TEST = [615, 0, 320, 0, 615, 240, 0, 0, 1]


def test_distortion_models_used_as_such_or_refused():
    """Issue 20: an 'equidistant' model with 4 coefficients was silently used as plumb_bob."""
    assert camera_model(K_TEST, [0.1, -0.2, 0.0, 0.0, 0.01], "plumb_bob")[1].shape == (5,)
    assert camera_model(K_TEST, [0.1] * 8, "rational_polynomial")[1].shape == (8,)
    assert not np.any(camera_model(K_TEST, [], "")[1])              # uncalibrated, no distortion
    with pytest.raises(ImageError, match="equidistant"):
        camera_model(K_TEST, [0.1, 0.0, 0.0, 0.0], "equidistant")   # not a pinhole model
    with pytest.raises(ImageError, match="'kannala' is not supported"):
        camera_model(K_TEST, [0.1] * 4, "kannala")
    with pytest.raises(ImageError, match="plumb_bob takes"):
        camera_model(K_TEST, [0.1] * 4, "plumb_bob")
    with pytest.raises(ImageError, match="rational_polynomial takes 8"):
        camera_model(K_TEST, [0.1] * 5, "rational_polynomial")
    with pytest.raises(ImageError, match="distortion_model '' is not supported"):
        camera_model(K_TEST, [0.1, 0, 0, 0, 0], "")
    with pytest.raises(ImageError, match="equidistant takes 4"):
        camera_from_info(K_TEST, [0.1] * 5, "equidistant", 640, 480)


def test_equidistant_image_is_rectified_through_the_fisheye_model():
    """Points drawn where cv2.fisheye projects them land, after rectification, where the pinhole K does."""
    K = np.asarray(K_TEST, dtype=float).reshape(3, 3)
    D4 = np.array([-0.05, 0.01, 0.0, 0.0])
    K_out, D_out, rectifier = camera_from_info(K_TEST, D4, "equidistant", 640, 480)
    assert rectifier is not None and not np.any(D_out) and np.allclose(K_out, K)
    points = np.array([[x, y, 1.0] for x in (-0.35, 0.0, 0.3) for y in (-0.25, 0.2)])
    distorted, _ = cv2.fisheye.projectPoints(points.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, D4)
    image = np.zeros((480, 640), np.uint8)
    for u, v in distorted.reshape(-1, 2):
        cv2.circle(image, (int(round(u)), int(round(v))), 4, 255, -1)
    rectified = rectifier.apply(image)
    pinhole = (K @ points.T).T
    pinhole = pinhole[:, :2] / pinhole[:, 2:]
    for u, v in pinhole:
        window = rectified[int(v) - 8:int(v) + 9, int(u) - 8:int(u) + 9].astype(float)
        vs, us = np.mgrid[int(v) - 8:int(v) + 9, int(u) - 8:int(u) + 9]
        assert window.sum() > 0
        centroid = ((us * window).sum() / window.sum(), (vs * window).sum() / window.sum())
        assert np.hypot(centroid[0] - u, centroid[1] - v) < 1.0
    # the same image read as plumb_bob would put the points elsewhere (the silent error of the issue)
    assert np.max(np.hypot(*(distorted.reshape(-1, 2) - pinhole).T)) > 3.0
