"""Region-of-interest detection (agv_aruco.roi) on frames rendered by agv_sim.render: crops give the
full frame's corners, a marker that left its crop is found by the fallback scan, the full scan comes
every roi.full_scan_every frames, the crops follow the camera's yaw."""
import dataclasses
import math

import numpy as np
import pytest

from agv_aruco.pipeline import VisionPipeline, estimate_for
from agv_aruco.roi import FALLBACK, FULL, ROI, merge_boxes, yaw_shift_px

OBS, THETA_P = (1.65, 1.2, math.pi / 2.0), 0.0
ROBOTS = [(2, (1.25, 2.23, 0.4), 0.0), (3, (2.05, 2.23, 2.6), 0.3)]     # 2 devices, diamonds 2 and 3 in view


def _pipe(params, hardware, scenario, **roi):
    p = dataclasses.replace(params, roi=dataclasses.replace(params.roi, **roi))
    return VisionPipeline(p, 1, hardware, scenario)


def _frame(renderer, obs=OBS, theta_p=THETA_P, robots=ROBOTS, seed=3):
    return renderer.render_from_pose(obs, theta_p, robots, rng=np.random.default_rng(seed))


def _markers(result):
    return dict(zip(result.marker_ids, result.marker_corners))


def test_crop_corners_equal_the_full_frame_corners(params, hardware, scenario, renderer):
    image = _frame(renderer)
    roi = _pipe(params, hardware, scenario, enabled=True)
    full = _pipe(params, hardware, scenario, enabled=False)
    first = roi.process(image, renderer.K, renderer.D, THETA_P, OBS)
    second = roi.process(image, renderer.K, renderer.D, THETA_P, OBS)
    reference = full.process(image, renderer.K, renderer.D, THETA_P, OBS)
    assert (first.scan, second.scan, reference.scan) == (FULL, ROI, FULL)
    got, want = _markers(second), _markers(reference)
    assert len(want) >= 12 and set(got) == set(want)
    for marker_id, corners in want.items():
        assert np.abs(got[marker_id] - corners).max() <= 1e-6
    for robot_id in (2, 3):        # the estimates downstream are the same too
        a, b = estimate_for(second, robot_id), estimate_for(reference, robot_id)
        assert np.allclose(a.relative, b.relative, atol=1e-9, rtol=0.0)
    assert sorted(lm.landmark_id for lm in second.landmarks) == [2, 3]


def test_crops_are_cheaper_than_the_frame(params, hardware, scenario, renderer):
    """The crops of a scene with markers cover a fraction of the image (what makes them cheaper)."""
    image = _frame(renderer)
    roi = _pipe(params, hardware, scenario, enabled=True)
    roi.process(image, renderer.K, renderer.D, THETA_P, OBS)
    crops, expected = roi.roi.plan(image.shape, renderer.K, THETA_P, OBS)
    area = sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in crops)
    assert expected == set(roi.roi.boxes) and 0 < area < 0.6 * image.size
    assert merge_boxes(crops) == crops                  # no two crops overlap


ONE = [(2, (1.25, 2.23, 0.4), 0.0)]
MOVED = [(2, (2.15, 2.23, 0.4), 0.0)]             # 0.9 m to the side: far outside its crops


def test_a_marker_that_left_its_crop_is_found_by_the_fallback_scan(params, hardware, scenario, renderer):
    roi = _pipe(params, hardware, scenario, enabled=True, full_scan_every=100, lost_scan_same_frame=True)
    full = _pipe(params, hardware, scenario, enabled=False)
    assert roi.process(_frame(renderer, robots=ONE), renderer.K, renderer.D, THETA_P, OBS).scan == FULL
    image = _frame(renderer, robots=MOVED, seed=4)
    result = roi.process(image, renderer.K, renderer.D, THETA_P, OBS)
    reference = full.process(image, renderer.K, renderer.D, THETA_P, OBS)
    assert result.scan == FALLBACK
    assert estimate_for(result, 2) is not None
    assert set(result.marker_ids) == set(reference.marker_ids)
    assert roi.scans[FULL] == 1 and roi.scans[FALLBACK] == 1


def test_a_marker_that_left_its_crop_is_found_in_the_next_frame(params, hardware, scenario, renderer):
    """roi.lost_scan_same_frame false (the default): the loss makes the next frame a full scan."""
    roi = _pipe(params, hardware, scenario, enabled=True, full_scan_every=100, lost_scan_same_frame=False)
    assert roi.process(_frame(renderer, robots=ONE), renderer.K, renderer.D, THETA_P, OBS).scan == FULL
    image = _frame(renderer, robots=MOVED, seed=4)
    lost = roi.process(image, renderer.K, renderer.D, THETA_P, OBS)
    assert lost.scan == ROI and estimate_for(lost, 2) is None
    found = roi.process(image, renderer.K, renderer.D, THETA_P, OBS)
    assert found.scan == FULL and estimate_for(found, 2) is not None
    assert roi.process(image, renderer.K, renderer.D, THETA_P, OBS).scan == ROI     # and back to crops


def test_the_full_scan_comes_every_n_frames(params, hardware, scenario, renderer):
    image = _frame(renderer)
    roi = _pipe(params, hardware, scenario, enabled=True, full_scan_every=4)
    scans = [roi.process(image, renderer.K, renderer.D, THETA_P, OBS).scan for _ in range(10)]
    assert scans == [FULL, ROI, ROI, ROI, FULL, ROI, ROI, ROI, FULL, ROI]
    once = _pipe(params, hardware, scenario, enabled=True, full_scan_every=1)
    assert {once.process(image, renderer.K, renderer.D, THETA_P, OBS).scan for _ in range(3)} == {FULL}
    off = _pipe(params, hardware, scenario, enabled=False)
    assert {off.process(image, renderer.K, renderer.D, THETA_P, OBS).scan for _ in range(3)} == {FULL}


def test_no_prior_a_stamp_gap_or_another_image_size_scan_the_full_frame(params, hardware, scenario, renderer):
    roi = _pipe(params, hardware, scenario, enabled=True, max_gap_s=0.2)
    empty = _frame(renderer, obs=(2.0, 1.5, -math.pi / 2.0), robots=[])       # facing the open side: no marker
    assert roi.process(empty, renderer.K, renderer.D, THETA_P, None).marker_ids == []
    image = _frame(renderer)
    assert roi.process(image, renderer.K, renderer.D, THETA_P, OBS, stamp_s=10.0).scan == FULL   # no prior
    assert roi.process(image, renderer.K, renderer.D, THETA_P, OBS, stamp_s=10.1).scan == ROI
    assert roi.process(image, renderer.K, renderer.D, THETA_P, OBS, stamp_s=10.5).scan == FULL   # 0.4 s gap
    assert roi.process(image, renderer.K, renderer.D, THETA_P, OBS, stamp_s=10.4).scan == FULL   # back in time
    assert roi.process(image[:400], renderer.K, renderer.D, THETA_P, OBS).scan == FULL           # other size


@pytest.mark.parametrize("dtheta", [0.06, -0.06])
def test_the_crops_follow_the_cameras_yaw(params, hardware, scenario, renderer, dtheta):
    """The platform turned by 0.06 rad between frames (~37 px): the predicted shift has the markers'
    sign and size, the crops (with a margin of only 16 px + 0.25 x shift) still hold every marker."""
    roi = _pipe(params, hardware, scenario, enabled=True, margin_side_fraction=0.0, margin_motion_fraction=0.25,
                entry_strip_px=0.0)
    full = _pipe(params, hardware, scenario, enabled=False)
    before = roi.process(_frame(renderer), renderer.K, renderer.D, THETA_P, OBS)
    image = _frame(renderer, theta_p=THETA_P + dtheta, seed=5)
    after = full.process(image, renderer.K, renderer.D, THETA_P + dtheta, OBS)
    a, b = _markers(before), _markers(after)
    common = sorted(set(a) & set(b))
    assert len(common) >= 8
    for m in common:
        observed = float(b[m][:, 0].mean() - a[m][:, 0].mean())
        predicted = float(yaw_shift_px(a[m][:, 0].mean(), renderer.K, dtheta))
        assert abs(predicted) > 30.0 and abs(observed - predicted) < 0.2 * abs(predicted) + 3.0
    result = roi.process(image, renderer.K, renderer.D, THETA_P + dtheta, OBS)
    assert result.scan == ROI
    assert set(result.marker_ids) >= set(b) - {m for m in b if b[m][:, 0].min() < 40 or b[m][:, 0].max() > 600}


def test_a_marker_entering_the_view_is_found_in_the_entry_strip(params, hardware, scenario, renderer):
    """The camera turns: a device entering the view at the side it turns away from is found in the same
    frame (the strip), without a full scan."""
    roi = _pipe(params, hardware, scenario, enabled=True, full_scan_every=100)
    full = _pipe(params, hardware, scenario, enabled=False)
    obs, theta_p = OBS, THETA_P
    seen_before = set(roi.process(_frame(renderer), renderer.K, renderer.D, theta_p, obs).marker_ids)
    for k in range(1, 8):            # turning to the right (dtheta < 0): the scene moves left, enters on the right
        theta_p = THETA_P - 0.05 * k
        image = _frame(renderer, theta_p=theta_p, seed=10 + k)
        result = roi.process(image, renderer.K, renderer.D, theta_p, obs)
        reference = full.process(image, renderer.K, renderer.D, theta_p, obs)
        assert result.scan in (ROI, FALLBACK)
        assert set(result.marker_ids) >= set(reference.marker_ids)
    assert set(result.marker_ids) - seen_before         # new markers came in on the way


@pytest.mark.parametrize("memory", [0, 2])
def test_a_marker_back_after_two_frames_is_found_in_its_remembered_crop(params, hardware, scenario, renderer, memory):
    """Robot 3 hidden for two frames (the first a crop frame that loses it, the second the full scan that
    follows), then back: with roi.memory_frames 2 its old crops are searched and it is found without a full
    scan; without the memory only the next full scan would find it."""
    roi = _pipe(params, hardware, scenario, enabled=True, full_scan_every=100, memory_frames=memory)
    both, only_2 = ROBOTS, ROBOTS[:1]
    scans = []
    for robots, seed in ((both, 3), (only_2, 4), (only_2, 5), (both, 6)):
        result = roi.process(_frame(renderer, robots=robots, seed=seed), renderer.K, renderer.D, THETA_P, OBS)
        scans.append(result.scan)
    assert scans == [FULL, ROI, FULL, ROI]
    assert (estimate_for(result, 3) is not None) == (memory == 2)
    assert estimate_for(result, 2) is not None
