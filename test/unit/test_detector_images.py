"""TagDetector on independent test images (autocharge.testing.synthetic: a printed 36h11 tag at a known
pose, exact homography, anti-aliased), scored against issue 9's bars, plus what each part of
the detector adds: the border setting, the edge-line corners, tracking, the covariance.

The set: poses over 0.3-3.5 m, yaw up to 60 deg against the line of sight, a quarter with the
tag's white margin within 4 px of the image border; clean, noisy and slightly blurred images
in turn (synthetic.VARIANTS), all seeded.
"""
import math

import cv2
import numpy as np
import pytest

from autocharge.testing import synthetic
from autocharge.perception import tag_image
from autocharge.perception.detector import DetectorConfig, TagDetector, rotation_angle
from autocharge.ros.detector_node import rotate_covariance

K = synthetic.camera_matrix()
SIZE = tag_image.DEFAULT_SIZE          # [m]
COUNT = 240                            # images of the scored set
NEAR_COUNT = 60                        # extra images under 1 m (the set has few there)
SEED = 11

# issue 9's bars
MIN_FOUND = 0.99                       # [-] share of the tags in view with a pose
MAX_RANGE_BIAS = 0.001                 # [-] |median relative range error|
MAX_TRANSLATION = {(0.0, 1.0): 0.001, (1.0, 2.0): 0.005, (2.0, 3.5): 0.015}   # [m] medians
# what the test must tell apart: cv2.aruco's sub-pixel corners are biased long by ~0.8 %
SUBPIX_MIN_RANGE_BIAS = 0.004          # [-]
EDGE_CORNER_TOL = 0.05                 # [px] median corner error of the edge-line corners
COVARIANCE_RTOL = 0.02                 # [-] hand-computed variance against the detector's


def score(detector, images):
    results = []
    for truth, _, image in images:
        dets = [d for d in detector.detect(image, K) if d.id == 0]
        t = dets[0].T_best if dets else None
        results.append((truth, t, bool(dets) and dets[0].ok))
    return synthetic.score_poses(results)


@pytest.fixture(scope="module")
def images():
    return (list(synthetic.image_set(COUNT, SEED, K))
            + list(synthetic.image_set(NEAR_COUNT, SEED + 1, K, ranges=(0.3, 1.0))))


def test_bars_of_issue_9(images):
    s = score(TagDetector(), images)
    print(synthetic.format_score(s))
    assert s["found"] >= MIN_FOUND
    assert abs(s["range_bias"]) <= MAX_RANGE_BIAS
    for band, limit in MAX_TRANSLATION.items():
        n, median = s["translation"][band]
        assert n >= 30, band                   # enough images in the band to mean something
        assert median <= limit, (band, median)
    assert s["wrong_confident"] == 0, s["orientation_error"]
    assert s["confident"] >= 0.8               # far poses mostly say their orientation too


def test_subpix_corners_fail_the_range_bar(images):
    # the baseline the bars are there for: same images, cv2.aruco's sub-pixel corners
    s = score(TagDetector(DetectorConfig(corner_refinement="subpix")), images)
    assert s["range_bias"] > SUBPIX_MIN_RANGE_BIAS
    assert s["translation"][(2.0, 3.5)][1] > MAX_TRANSLATION[(2.0, 3.5)]
    assert s["wrong_confident"] == 0           # less accurate, but still honest


def test_tags_at_the_image_border_are_found():
    border = list(synthetic.image_set(60, SEED + 2, K, border_share=1.0))
    assert score(TagDetector(), border)["found"] >= MIN_FOUND
    # cv2.aruco's default keeps no contour within 3 px of the border, and misses many of them
    params = cv2.aruco.DetectorParameters()
    aruco = cv2.aruco.ArucoDetector(tag_image.dictionary(tag_image.DEFAULT_DICTIONARY), params)
    found = [len(aruco.detectMarkers(image)[0]) > 0 for _, _, image in border]
    assert np.mean(found) < 0.9


def test_edge_line_corners_are_unbiased():
    # corner error along the outward diagonal: edge lines about 0, subpix inward
    t = synthetic.tag_pose(0.05, -0.02, 1.2, math.radians(25.0), math.radians(5.0))
    image = synthetic.render_tag(t, K, noise_stddev=0.004, seed=2)
    truth = synthetic.tag_corners_px(t, K)
    out = (truth - truth.mean(axis=0))
    out /= np.linalg.norm(out, axis=1)[:, None]
    shifts = {}
    for mode in ("edge_lines", "subpix"):
        det = TagDetector(DetectorConfig(corner_refinement=mode)).detect(image, K)[0]
        shifts[mode] = np.sum((det.corners - truth) * out, axis=1)
        if mode == "edge_lines":
            assert np.median(np.linalg.norm(det.corners - truth, axis=1)) < EDGE_CORNER_TOL
    assert abs(np.mean(shifts["edge_lines"])) < EDGE_CORNER_TOL
    assert np.mean(shifts["subpix"]) < -2 * EDGE_CORNER_TOL


def receding_tag(detector, tracking, yaw=math.radians(10.0)):
    """A tag turned 10 deg, going from 1.5 to 3.4 m in 20 frames 0.1 s apart (a robot backing
    away). Returns [(detection, truth)]."""
    out = []
    for i, r in enumerate(np.linspace(1.5, 3.4, 20)):
        truth = synthetic.tag_pose(0.1, 0.0, r, yaw)
        image = synthetic.render_tag(truth, K, noise_stddev=0.01, seed=i)
        out.append((detector.detect(image, K, t=0.1 * i if tracking else None)[0], truth))
    return out


def test_tracking_keeps_far_orientations_confident_and_right():
    alone = receding_tag(TagDetector(), tracking=False)
    tracked = receding_tag(TagDetector(), tracking=True)
    n_alone = sum(d.ok for d, _ in alone)
    n_tracked = sum(d.ok for d, _ in tracked)
    assert n_tracked > n_alone                       # far frames ambiguous on their own
    assert all(d.tracked for d, _ in tracked[1:])
    for d, truth in tracked:
        if d.ok:
            assert rotation_angle(d.T_best[:3, :3], truth[:3, :3]) < math.radians(10.0)


def test_track_not_used_after_a_jump_or_too_late():
    det = TagDetector()
    image = synthetic.render_tag(synthetic.tag_pose(0.0, 0.0, 1.0, 0.3), K)
    assert det.detect(image, K, t=0.0)[0].ok
    far = synthetic.render_tag(synthetic.tag_pose(0.5, 0.0, 2.0, 0.3), K)
    assert not det.detect(far, K, t=0.1)[0].tracked                # moved 1.1 m > 0.2 x 2 m
    assert det.detect(far, K, t=0.2)[0].tracked                    # still there
    late = 0.2 + det.config.max_track_age + 0.1
    assert not det.detect(far, K, t=late)[0].tracked
    assert not det.detect(far, K, t=late - 0.3)[0].tracked          # time going back


def test_camera_motion_moves_the_tracked_pose():
    # the camera turns 20 deg about its vertical (optical y) axis between two frames: the tag
    # jumps in the image by more than the track gate unless the motion is given
    turn = np.eye(4)
    turn[:3, :3] = cv2.Rodrigues(np.array([0.0, math.radians(20.0), 0.0]))[0]
    t_fixed_tag = synthetic.tag_pose(0.0, 0.0, 1.5, math.radians(15.0))
    first = synthetic.render_tag(t_fixed_tag, K)
    second = synthetic.render_tag(np.linalg.inv(turn) @ t_fixed_tag, K)
    with_odom, without = TagDetector(), TagDetector()
    assert with_odom.detect(first, K, t=0.0, T_fixed_camera=np.eye(4))[0].ok
    assert without.detect(first, K, t=0.0)[0].ok
    assert with_odom.detect(second, K, t=0.1, T_fixed_camera=turn)[0].tracked
    assert not without.detect(second, K, t=0.1)[0].tracked


def test_covariance_of_a_head_on_tag_by_hand():
    # Square on, centred, at z: the corners (+-s/2, +-s/2) move by du/dz = -f X / z^2 each, and
    # by symmetry z is independent of the other five; so var(z) = sigma^2 z^4 / (2 f^2 s^2)
    z, sigma = 2.0, 0.1
    t = synthetic.tag_pose(0.0, 0.0, z)
    detector = TagDetector()
    det = detector.pose_from_corners(0, synthetic.tag_corners_px(t, K), K, corner_sigma=sigma)
    # exact corners: the noise is the given one over the floor
    var = sigma ** 2 + detector.config.corner_noise ** 2
    assert det.corner_sigma ** 2 == pytest.approx(var)
    f = K[0, 0]
    assert det.covariance[2, 2] == pytest.approx(var * z ** 4 / (2 * f ** 2 * SIZE ** 2),
                                                 rel=COVARIANCE_RTOL)
    assert np.allclose(det.covariance, det.covariance.T)
    # the output frame turns both blocks: z of the optical frame is x of camera_link
    r = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])   # link <- optical
    turned = rotate_covariance(det.covariance, r)
    assert turned[0, 0] == pytest.approx(det.covariance[2, 2])
    assert turned[3, 3] == pytest.approx(det.covariance[5, 5])
