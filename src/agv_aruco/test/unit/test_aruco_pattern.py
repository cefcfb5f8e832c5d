"""Pattern (model-based) refinement of small device markers (agv_aruco.pattern)."""
import dataclasses
import math
import os
import sys

import cv2
import numpy as np
import pytest

from agv_common.transforms import relative2d

from agv_aruco.pattern import marker_bits, refine_pattern
from agv_aruco.pipeline import VisionPipeline, estimate_for

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
import run_bench  # noqa: E402  (the vision bench's device cases and true corners)

OTHER = 2


def _outward(truth, corners):
    out = truth - truth.mean(axis=0)
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    return np.sum((corners - truth) * out, axis=1)


def test_marker_bits_are_the_dictionary_pattern():
    bits = marker_bits("DICT_5X5_1000", 11, 7)
    assert bits.shape == (7, 7)
    assert not bits[0].any() and not bits[-1].any() and not bits[:, 0].any() and not bits[:, -1].any()
    image = cv2.aruco.generateImageMarker(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_5X5_1000), 11, 70)
    assert np.array_equal(bits, (image[5::10, 5::10] > 127).astype(np.int8))


def test_small_device_markers_are_unbiased(params, hardware, scenario, renderer):
    """Noise-free rendered devices 2-3 m away (12-20 px hexagon markers, on faces with a 0.39-module
    quiet zone): the edge lines leave the corners ~0.4 px inside on average; the pattern fit within
    0.1 px, and fewer corners more than 1 px off."""
    off = _detector(params, pattern_refine_max_side_px=0.0)
    assert params.detector.pattern_refine_max_side_px >= 20.0
    signed = {"edge": [], "pattern": []}
    rng = np.random.default_rng(5)
    for _ in range(40):
        obs, theta_p, other, other_tp = run_bench.device_case(rng)
        if math.hypot(*relative2d(obs, other)[:2]) < 2.0:
            continue
        image = renderer.render_from_pose(obs, theta_p, [(OTHER, other, other_tp)], rng=None)
        for name, p in (("edge", off), ("pattern", params)):
            est = estimate_for(VisionPipeline(p, 1, hardware, scenario).process(
                image, renderer.K, renderer.D, theta_p, obs, method="paper"), OTHER)
            if est is None:
                continue
            for f in est.faces:
                if f.face.part == "hexagon" and math.sqrt(f.pose.area_px) <= 20.0:
                    truth = run_bench.true_corners(f.face, other, other_tp, obs, theta_p, renderer, hardware)
                    signed[name].extend(_outward(truth, f.pose.corners_px).tolist())
    edge, pattern = np.array(signed["edge"]), np.array(signed["pattern"])
    assert len(edge) >= 40 and len(pattern) >= 40
    assert edge.mean() < -0.25                           # the bias this module removes
    assert abs(pattern.mean()) < 0.1
    assert np.mean(np.abs(pattern) > 1.0) < np.mean(np.abs(edge) > 1.0)


def _detector(params, **changes):
    return dataclasses.replace(params, detector=dataclasses.replace(params.detector, **changes))


def _far_device_frame(renderer, rng):
    """A noise-free frame of the other robot's device 2-3 m away (small hexagon markers)."""
    while True:
        obs, theta_p, other, other_tp = run_bench.device_case(rng)
        if math.hypot(*relative2d(obs, other)[:2]) >= 2.0:
            return obs, theta_p, renderer.render_from_pose(obs, theta_p, [(OTHER, other, other_tp)], rng=None)


def test_the_fit_parameters_reach_the_pipeline(params, hardware, scenario, renderer):
    """aruco.yaml's pattern_refine_* keys drive the fit: with a convergence bound no fit can meet, every
    small marker keeps its edge-line corners (counted as pattern_refine_failed), as with the fit off."""
    obs, theta_p, image = _far_device_frame(renderer, np.random.default_rng(7))
    corners = {}
    for name, p in (("off", _detector(params, pattern_refine_max_side_px=0.0)),
                    ("unmet", _detector(params, pattern_refine_max_move_modules=1e-9)), ("on", params)):
        pipe = VisionPipeline(p, 1, hardware, scenario)
        est = estimate_for(pipe.process(image, renderer.K, renderer.D, theta_p, obs, method="paper"), OTHER)
        assert est is not None
        corners[name] = (np.concatenate([f.pose.corners_px for f in est.faces]), pipe.counters["pattern_refine_failed"])
    assert corners["unmet"][1] > 0 and corners["on"][1] < corners["unmet"][1]
    np.testing.assert_array_equal(corners["unmet"][0], corners["off"][0])
    assert not np.array_equal(corners["on"][0], corners["off"][0])


def test_failures_give_none():
    bits = marker_bits("DICT_5X5_1000", 11, 7)
    flat = np.full((60, 60), 128, np.uint8)
    square = np.array([[20.0, 20.0], [34.0, 20.0], [34.0, 34.0], [20.0, 34.0]])
    assert refine_pattern(flat, square, bits) is None                       # no contrast
    assert refine_pattern(flat, np.full((4, 2), np.nan), bits) is None      # NaN corners
    assert refine_pattern(flat, np.zeros((4, 2)), bits) is None             # degenerate quad


@pytest.mark.parametrize("surround,bound", [(200, 0.15), (60, 0.9)])
@pytest.mark.parametrize("shift", [(0.0, 0.0), (0.7, -0.4)])
def test_recovers_a_drawn_marker(shift, surround, bound):
    """A 14 px marker drawn in code (8x oversampled, area-averaged, 0.5 px optical blur) with a quiet
    zone of 0.39 module, started from corners 1 px inside. Beyond the quiet zone a light grey (like the
    neighbouring white face on the device): within 0.15 px. A dark grey there biases the outer edges'
    crossings (README "At range": a known limit): within 0.9 px only."""
    bits = marker_bits("DICT_5X5_1000", 23, 7)
    over, module = 8, 2.0                                  # px per module in the image
    big = np.full((60 * over, 60 * over), surround, np.uint8)
    x0, y0 = (18.0 + shift[0]) * over, (16.0 + shift[1]) * over
    q = 0.39 * module * over
    big[int(y0 - q):int(y0 + 7 * module * over + q), int(x0 - q):int(x0 + 7 * module * over + q)] = 230
    cell = int(module * over)
    for j in range(7):
        for i in range(7):
            if not bits[j, i]:
                big[int(y0) + j * cell:int(y0) + (j + 1) * cell, int(x0) + i * cell:int(x0) + (i + 1) * cell] = 30
    image = cv2.GaussianBlur(cv2.resize(big, (60, 60), interpolation=cv2.INTER_AREA), (0, 0), 0.5)
    lo_x, lo_y = int(x0) / over - 0.5, int(y0) / over - 0.5
    side = 7 * cell / over
    truth = np.array([[lo_x, lo_y], [lo_x + side, lo_y], [lo_x + side, lo_y + side], [lo_x, lo_y + side]])
    start = truth + np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]]) * 0.7
    fitted = refine_pattern(image, start, bits)
    assert fitted is not None
    assert np.abs(fitted - truth).max() < bound


def test_many_markers_in_one_batch():
    """A frame's worth of small markers in one call (the samples exceed one cv2.remap map's 32767 rows):
    the same corners as one by one."""
    from agv_aruco.pattern import refine_patterns
    rng = np.random.default_rng(3)
    image = rng.integers(0, 255, (120, 160)).astype(np.uint8)
    image = cv2.GaussianBlur(image, (0, 0), 1.0)
    corners = np.array([[[x, y], [x + 14.0, y], [x + 14.0, y + 14.0], [x, y + 14.0]]
                        for x in (10.0, 40.0, 70.0, 100.0) for y in (10.0, 50.0, 90.0)])
    bits = [marker_bits("DICT_5X5_1000", 11 + i, 7) for i in range(len(corners))]
    batch, ok = refine_patterns(image, corners, bits)
    assert batch.shape == corners.shape and np.isfinite(batch).all()
    for i in range(len(corners)):
        one = refine_pattern(image, corners[i], bits[i])
        assert (one is None) == (not ok[i])
        if one is not None:
            assert np.allclose(one, batch[i], atol=1e-6)
