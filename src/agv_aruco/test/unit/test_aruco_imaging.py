"""Image and camera_info decoding without cv_bridge, and every bad input the node must survive."""
import math
import re

import numpy as np
import pytest

from agv_aruco.imaging import ImageError, camera_model, check_image_size, decode_gray, encode_bgr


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
