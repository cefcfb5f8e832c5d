"""Edge-line corner refinement on small markers made in code (supersampled, area-averaged)."""
import cv2
import numpy as np

from agv_common import textures

from agv_aruco.params import load_params
from agv_aruco.pipeline import make_detector
from agv_aruco.refine import refine_corners

OVERSAMPLE = 8


def small_marker(scale, offset_px):
    """A 5x5 marker (with its one-module quiet zone) drawn at ``scale`` image px per texture px,
    top-left of the texture at ``offset_px``; returns (image, true corners (4, 2), modules)."""
    d = textures.dictionary("DICT_5X5_1000")
    tex, _ = textures.marker_texture(d, 11)                     # 8 px per module, 1 module quiet zone
    n = int(round(tex.shape[0] * scale * OVERSAMPLE))
    big = np.full((60 * OVERSAMPLE, 60 * OVERSAMPLE), 128, np.uint8)
    o = int(offset_px * OVERSAMPLE)
    big[o:o + n, o:o + n] = cv2.resize(tex, (n, n), interpolation=cv2.INTER_NEAREST)
    image = cv2.resize(big, (60, 60), interpolation=cv2.INTER_AREA)
    lo = (o + 8 * scale * OVERSAMPLE) / OVERSAMPLE - 0.5        # marker edge, pixel-centre convention
    hi = (o + (tex.shape[0] - 8) * scale * OVERSAMPLE) / OVERSAMPLE - 0.5
    return image, np.array([[lo, lo], [hi, lo], [hi, hi], [lo, hi]]), d.markerSize + 2


def test_refined_corners_are_unbiased_on_small_markers():
    params = load_params()
    det = params.detector
    detector = make_detector(params)
    opencv_err, refined_err = [], []
    for scale in (0.2, 0.25, 0.3):                              # 11-17 px markers
        for offset in np.linspace(5.0, 6.0, 5):
            image, truth, modules = small_marker(scale, offset)
            corners, ids, _ = detector.detectMarkers(image)
            if ids is None:
                continue
            c = corners[0].reshape(4, 2)
            r = refine_corners(image, [c], modules, det.edge_refine_passes, det.edge_refine_side_fraction,
                               det.edge_refine_points_per_side, det.edge_refine_min_contrast_gray,
                               det.edge_refine_profile)[0]
            side = truth[1, 0] - truth[0, 0]
            opencv_err.append(((c[1, 0] - c[0, 0]) - side) / side)
            refined_err.append(((r[1, 0] - r[0, 0]) - side) / side)
    assert len(refined_err) >= 10
    assert np.mean(opencv_err) < -0.03                           # OpenCV: markers ~5 % too small
    assert abs(np.mean(refined_err)) < 0.015
    assert np.median(np.abs(refined_err)) < np.median(np.abs(opencv_err)) / 2.0


def test_flat_image_keeps_the_corners():
    params = load_params()
    det = params.detector
    corners = np.array([[10.0, 10.0], [30.0, 10.0], [30.0, 30.0], [10.0, 30.0]])
    out = refine_corners(np.full((40, 40), 128, np.uint8), [corners], 7, det.edge_refine_passes,
                         det.edge_refine_side_fraction, det.edge_refine_points_per_side,
                         det.edge_refine_min_contrast_gray, det.edge_refine_profile)
    assert np.array_equal(out[0], corners)
    assert refine_corners(np.zeros((5, 5), np.uint8), [], 7, 2, (0.2, 0.8), 8, 20.0, (-0.5, 1.0, 13)) == []


def corner_errors(passes, profile, scales=(0.2, 0.25, 0.3, 0.4, 0.5)):
    """Largest corner error (px) of each refined small marker (11-28 px) against its true corners."""
    params = load_params()
    det = params.detector
    detector = make_detector(params)
    errors = []
    for scale in scales:
        for offset in np.linspace(5.0, 6.0, 7):
            image, truth, modules = small_marker(scale, offset)
            corners, ids, _ = detector.detectMarkers(image)
            if ids is None:
                continue
            r = refine_corners(image, [corners[0].reshape(4, 2)], modules, passes, det.edge_refine_side_fraction,
                               det.edge_refine_points_per_side, det.edge_refine_min_contrast_gray, profile)[0]
            errors.append(float(np.abs(r - truth).max()))
    return np.array(errors)


def test_one_pass_with_an_outward_reaching_profile_beats_two_symmetric_passes():
    """OpenCV's corners lie inside the true border, so a profile of +-0.5 module (the default) around
    the first side line misses part of the transition: one such pass leaves over 0.3 px (0.52 px with
    OpenCV's bit margin 0.13, whose decoded candidates of the same markers start from other threshold
    windows' contours), two still 0.28 px. Reaching 1 module outwards, one pass gets every corner within
    0.25 px (not the default: docs/BENCHMARKS.md "vision", variants tried)."""
    symmetric = (-0.5, 0.5, 9)
    default = load_params().detector
    assert default.edge_refine_passes == 2 and default.edge_refine_profile == symmetric
    one, two = corner_errors(1, symmetric), corner_errors(2, symmetric)
    wide = corner_errors(1, (-0.5, 1.0, 13))
    assert len(wide) == len(two) >= 30
    assert one.max() > 0.3 and two.max() > 0.25
    assert wide.max() < 0.25 and np.percentile(wide, 90) < np.percentile(two, 90)
