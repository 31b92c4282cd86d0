"""TagDetector on synthetic images of known pose (no roscore).

Each image is made like a camera would see the tag: the tag's outline corners are projected
with a pinhole K at 4x the resolution, the tag bitmap is warped there (cv2.warpPerspective)
and the result shrunk with INTER_AREA (anti-aliased edges, as rendered frames have), plus a
little seeded noise. The camera is the simulation's: 640x480, 60 deg horizontal FOV.
"""
import math

import cv2
import numpy as np
import pytest

from autocharge.perception import tag_image
from autocharge.config import ConfigError
from autocharge.perception.detector import (DetectionInputError, DetectorConfig, TagDetector,
                                            rotation_angle)

WIDTH, HEIGHT = 640, 480                     # [px]
FX = 554.26                                  # [px] 60 deg horizontal FOV at 640 px
K = np.array([[FX, 0.0, 320.0], [0.0, FX, 239.0], [0.0, 0.0, 1.0]])
SIZE = 0.15                                  # [m] black square
SUPERSAMPLE = 4

# Tolerances, from the measured spread on such images (see the report in the README)
POSITION_TOL_FRACTION = 0.015   # [-] of the distance: 1.5 cm at 1 m
POSITION_TOL_MIN = 0.003        # [m]
YAW_TOL = math.radians(2.0)     # [rad]
CORNER_TOL = 0.5                # [px]


def tag_pose(distance, yaw, lateral=0.0, height=0.0):
    """T_optical_tag of a tag centred at (lateral [m] right, height [m] up, distance [m] ahead),
    turned by yaw [rad] about its own y (up) axis; yaw 0 faces the camera squarely."""
    c, s = math.cos(yaw), math.sin(yaw)
    t = np.eye(4)
    # tag x = optical x, tag y (up) = optical -y, tag z (towards the camera) = optical -z
    t[:3, :3] = np.diag([1.0, -1.0, -1.0]) @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    t[:3, 3] = (lateral, -height, distance)
    return t


def project(t_optical_tag, points, k=K):
    """Pixel coordinates of tag-frame points [m] (pinhole, no distortion)."""
    p = (t_optical_tag[:3, :3] @ np.asarray(points).T).T + t_optical_tag[:3, 3]
    uv = (k @ p.T).T
    return uv[:, :2] / uv[:, 2:]


def render(tags, background=128, noise=2.0, seed=0, k=K):
    """uint8 gray image of the given [(T_optical_tag, id)] tags (DICT_APRILTAG_36h11, SIZE)."""
    ss = SUPERSAMPLE
    k_big = k.copy()
    k_big[:2] *= ss
    k_big[:2, 2] += (ss - 1) / 2.0   # pixel centres: big pixel j is small pixel (j + 0.5)/ss - 0.5
    big = np.full((HEIGHT * ss, WIDTH * ss), background, np.uint8)
    for t, marker_id in tags:
        bitmap, _ = tag_image.tag_bitmap(tag_image.DEFAULT_DICTIONARY, marker_id, cell_px=32)
        n = bitmap.shape[0]
        h = tag_image.physical_size(SIZE) / 2.0   # the whole picture, margin included
        outline = project(t, [[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]], k_big)
        src = np.array([[-0.5, -0.5], [n - 0.5, -0.5], [n - 0.5, n - 0.5], [-0.5, n - 0.5]])
        hom = cv2.getPerspectiveTransform(src.astype(np.float32), outline.astype(np.float32))
        warped = cv2.warpPerspective(bitmap, hom, big.shape[::-1], flags=cv2.INTER_LINEAR)
        mask = cv2.warpPerspective(np.full_like(bitmap, 255), hom, big.shape[::-1])
        big = np.where(mask > 127, warped, big)
    img = cv2.resize(big, (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA).astype(float)
    img += np.random.default_rng(seed).normal(0.0, noise, img.shape)
    return np.clip(img + 0.5, 0, 255).astype(np.uint8)


def yaw_of(t_optical_tag):
    """Yaw [rad] of the tag about its up axis, as tag_pose defines it (from the tag normal)."""
    n = t_optical_tag[:3, 2]
    return math.atan2(n[0], -n[2])


def position_tol(distance):
    return max(POSITION_TOL_MIN, POSITION_TOL_FRACTION * distance)


@pytest.fixture(scope="module")
def detector():
    return TagDetector(DetectorConfig(marker_size=SIZE))


# (distance [m], yaw [deg], lateral [m]): near, far, turned both ways, off-centre
POSES = [(0.5, 0.0, 0.0), (0.8, 25.0, -0.1), (1.0, -30.0, 0.15), (1.5, 40.0, 0.3),
         (1.5, -15.0, -0.4), (2.0, 30.0, 0.2)]


@pytest.mark.parametrize("distance,yaw_deg,lateral", POSES)
def test_pose_of_known_tag(detector, distance, yaw_deg, lateral):
    truth = tag_pose(distance, math.radians(yaw_deg), lateral)
    dets = detector.detect(render([(truth, 0)]), K)
    assert [d.id for d in dets] == [0]
    det = dets[0]
    assert det.ok, det.reason
    t = det.T_optical_tag
    assert np.linalg.norm(t[:3, 3] - truth[:3, 3]) < position_tol(distance)
    assert abs(yaw_of(t) - math.radians(yaw_deg)) < YAW_TOL
    assert np.allclose(t[:3, :3].T @ t[:3, :3], np.eye(3), atol=1e-9)
    assert 0 < det.confidence <= 100
    assert det.reprojection_error < 0.5


def test_head_on_tag_gives_the_ar_track_alvar_frame(detector):
    # 1 m straight ahead, facing the camera: tag x = optical x (right), tag y = optical -y (up),
    # tag z = optical -z (out of the face, towards the camera)
    det = detector.detect(render([(tag_pose(1.0, 0.0), 0)], noise=0.0), K)[0]
    assert det.ok, det.reason
    t = det.T_optical_tag
    assert np.allclose(t[:3, 3], [0.0, 0.0, 1.0], atol=position_tol(1.0))
    assert np.allclose(t[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=0.03)


def test_corners_in_tag_frame_order(detector):
    truth = tag_pose(1.0, math.radians(20.0), 0.1)
    det = detector.detect(render([(truth, 0)]), K)[0]
    expected = project(truth, tag_image.tag_corners(SIZE))   # TL, TR, BR, BL
    assert np.max(np.linalg.norm(det.corners - expected, axis=1)) < CORNER_TOL
    assert det.side == pytest.approx(np.min(np.linalg.norm(
        expected - np.roll(expected, -1, axis=0), axis=1)), abs=2 * CORNER_TOL)


def test_two_tags_sorted_by_id(detector):
    left, right = tag_pose(1.2, 0.3, -0.3), tag_pose(1.0, -0.2, 0.25)
    dets = detector.detect(render([(right, 7), (left, 3)]), K)
    assert [d.id for d in dets] == [3, 7]
    assert np.linalg.norm(dets[0].T_optical_tag[:3, 3] - left[:3, 3]) < position_tol(1.2)
    assert np.linalg.norm(dets[1].T_optical_tag[:3, 3] - right[:3, 3]) < position_tol(1.0)


def test_colour_and_16_bit_inputs_give_the_gray_result(detector):
    gray = render([(tag_pose(1.0, 0.4, 0.1), 0)])
    ref = detector.detect(gray, K)[0].T_optical_tag
    rgb = np.dstack([gray, gray, gray])
    rgba = np.dstack([gray, gray, gray, np.full_like(gray, 255)])
    for image, color in [(rgb, "rgb"), (rgb, "bgr"), (rgba, "rgb"), (rgba, "bgr"),
                         (gray.astype(np.uint16) * 257, "rgb"), (gray / 255.0, "rgb")]:
        det = detector.detect(image, K, color=color)[0]
        assert np.allclose(det.T_optical_tag, ref, atol=1e-3)


def test_lens_distortion_is_used():
    # barrel distortion: render the ideal image, then move every pixel where the lens puts it
    dist = np.array([-0.25, 0.08, 0.0, 0.0, 0.0])
    truth = tag_pose(1.0, math.radians(-25.0), -0.25)
    ideal = render([(truth, 0)]).astype(np.float32)
    grid = np.stack(np.meshgrid(np.arange(WIDTH), np.arange(HEIGHT)), -1).reshape(-1, 1, 2)
    undist = cv2.undistortPoints(grid.astype(np.float32), K, dist, P=K).reshape(HEIGHT, WIDTH, 2)
    image = cv2.remap(ideal, undist[..., 0], undist[..., 1], cv2.INTER_LINEAR).astype(np.uint8)
    detector = TagDetector(DetectorConfig(marker_size=SIZE))
    with_d = detector.detect(image, K, dist)[0].T_optical_tag
    without_d = detector.detect(image, K)[0].T_best
    err_with = np.linalg.norm(with_d[:3, 3] - truth[:3, 3])
    assert err_with < position_tol(1.0)
    assert abs(yaw_of(with_d) - math.radians(-25.0)) < YAW_TOL
    # the distortion matters here: ignoring it would be clearly worse
    assert np.linalg.norm(without_d[:3, 3] - truth[:3, 3]) > 2 * err_with


# --- ambiguity guard --------------------------------------------------------------------

def mirror_image():
    """A tag drawn as an exact rectangle (an affine image: no perspective at all) fits a tag
    turned +30 deg and one turned -30 deg equally well. Height 60 px = a 0.15 m tag at
    f * 0.15 / 60 = 1.39 m."""
    bitmap, side_px = tag_image.tag_bitmap(cell_px=32)
    scale = 60.0 / side_px
    affine = np.array([[scale * math.cos(math.radians(30.0)), 0, 300], [0, scale, 200]])
    return cv2.warpAffine(bitmap, affine, (WIDTH, HEIGHT), borderValue=128)


def test_mirror_ambiguous_tag_is_not_confident(detector):
    # IPPE's two solutions reproject the same: the orientation may not be trusted
    dets = detector.detect(mirror_image(), K)
    assert len(dets) == 1
    det = dets[0]
    assert not det.ok and det.ambiguous and det.T_optical_tag is None
    assert det.confidence == 0 and "ambiguous" in det.reason
    assert det.flip_angle > math.radians(40.0)      # the two solutions are ~60 deg apart
    assert det.probability < 0.75                    # nothing tells them apart: about 0.5
    # the covariance says so: the orientation spreads by a good part of the flip
    rot_std = math.sqrt(np.linalg.eigvalsh(det.covariance[3:, 3:]).max())
    assert rot_std > 0.4 * det.flip_angle
    # the position is still good: both solutions agree on it
    assert det.T_best[2, 3] == pytest.approx(FX * SIZE / 60.0, rel=0.03)


def test_small_turned_tag_has_a_good_position_and_a_wide_orientation(detector):
    # 4 m away and turned 35 deg: about 15 px wide. Its orientation is poorly known: the
    # covariance's rotation block is wider than a near tag's; its position is still good
    far = detector.detect(render([(tag_pose(4.0, math.radians(35.0), 0.3), 0)]), K)[0]
    near = detector.detect(render([(tag_pose(1.0, math.radians(35.0), 0.1), 0)]), K)[0]
    assert far.side < 20.0 and near.ok
    assert np.linalg.norm(far.T_best[:3, 3] - tag_pose(4.0, 0.0, 0.3)[:3, 3]) < 0.05 * 4.0
    assert np.trace(far.covariance[3:, 3:]) > 10 * np.trace(near.covariance[3:, 3:])
    if far.ok:
        assert abs(yaw_of(far.T_best) - math.radians(35.0)) < math.radians(10.0)


def test_small_head_on_tag_is_kept(detector):
    # small but seen square-on: both IPPE solutions agree, so there is nothing to mix up
    truth = tag_pose(4.5, 0.0, 0.0)
    det = detector.detect(render([(truth, 0)], noise=0.0), K)[0]
    assert det.side < 20.0
    assert det.flip_angle <= detector.config.max_flip_angle
    assert det.ok, det.reason
    assert np.linalg.norm(det.T_optical_tag[:3, 3] - truth[:3, 3]) < 0.05 * 4.5


def test_ambiguity_gate_is_a_parameter():
    # the same ambiguous rectangle passes when any probability will do
    det = TagDetector(DetectorConfig(min_probability=0.5)).detect(mirror_image(), K)[0]
    assert det.ok and not det.ambiguous and det.confidence > 0


def test_head_on_centred_tag_where_ippe_square_gives_nan(detector):
    # Corners cv2.aruco found in a simulated frame (robot 1 m straight in front of the tag):
    # exactly symmetric about the principal point (320, 239). solvePnP IPPE_SQUARE "succeeds"
    # with NaN here (opencv 5.1); the detector must still give the pose, which is hand-checked:
    # straight ahead at z = f * size / side = 554.2547 * 0.15 / 90.8295 = 0.91532 m.
    f = 320.0 / math.tan(1.0472 / 2.0)   # [px] the simulation's camera, to the last bit
    k = np.array([[f, 0.0, 320.0], [0.0, f, 239.0], [0.0, 0.0, 1.0]])
    corners = np.array([[274.5852355957031, 193.58522033691406],
                        [365.4147644042969, 193.58522033691406],
                        [365.4147644042969, 284.4147644042969],
                        [274.5852355957031, 284.4147644042969]])
    obj = tag_image.tag_corners(SIZE)
    assert not np.all(np.isfinite(cv2.solvePnPGeneric(
        obj, corners, k, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)[3]))   # the pitfall is real
    det = detector.pose_from_corners(0, corners, k)
    assert det.ok, det.reason
    assert np.allclose(det.T_optical_tag[:3, 3], [0.0, 0.0, 0.91532], atol=1e-4)
    assert np.allclose(det.T_optical_tag[:3, :3], np.diag([1.0, -1.0, -1.0]), atol=1e-3)


def test_non_finite_corners_are_rejected(detector):
    corners = project(tag_pose(1.0, 0.0), tag_image.tag_corners(SIZE))
    corners[1, 0] = np.nan
    det = detector.pose_from_corners(0, corners, K)
    assert not det.ok and det.T_best is None
    assert "finite" in det.reason


def test_reprojection_gate(detector):
    # corners that no square can produce (one corner pulled 15 px out)
    truth = tag_pose(1.0, 0.2)
    corners = project(truth, tag_image.tag_corners(SIZE))
    corners[2] += (15.0, 10.0)
    det = detector.pose_from_corners(0, corners, K)
    assert not det.ok and not det.ambiguous
    assert det.reprojection_error > detector.config.max_reprojection_error
    assert "reprojection" in det.reason


# --- bad input ----------------------------------------------------------------------------

def test_garbage_images_give_no_detection(detector):
    rng = np.random.default_rng(3)
    assert detector.detect(rng.integers(0, 256, (HEIGHT, WIDTH), dtype=np.uint8), K) == []
    assert detector.detect(np.zeros((HEIGHT, WIDTH), np.uint8), K) == []
    assert detector.detect(np.full((HEIGHT, WIDTH, 3), 255, np.uint8), K) == []
    assert detector.detect(np.zeros((2, 2), np.uint8), K) == []


@pytest.mark.parametrize("image", [
    None, np.zeros((0, 0), np.uint8), np.zeros(100, np.uint8), np.zeros((10, 10, 5), np.uint8),
    np.full((HEIGHT, WIDTH), np.nan), np.full((HEIGHT, WIDTH), np.inf, np.float32),
    np.zeros((HEIGHT, WIDTH), np.int32), np.zeros((HEIGHT, WIDTH), bool)])
def test_unusable_images_raise_a_clear_error(detector, image):
    with pytest.raises(DetectionInputError):
        detector.detect(image, K)


@pytest.mark.parametrize("k,d", [
    (np.zeros((3, 3)), None), (np.full((3, 3), np.nan), None), (np.eye(2), None),
    (K, [0.1, np.nan, 0, 0, 0]), (K, [0.1, 0.2, 0.3])])
def test_unusable_camera_models_raise_a_clear_error(detector, k, d):
    image = render([(tag_pose(1.0, 0.0), 0)])
    with pytest.raises(DetectionInputError):
        detector.detect(image, k, d)


def test_bad_configuration_is_refused():
    with pytest.raises(ConfigError):
        DetectorConfig(marker_size=0.0)
    with pytest.raises(ConfigError):
        DetectorConfig(marker_size=float("nan"))
    with pytest.raises(ConfigError):
        DetectorConfig(dictionary="DICT_NO_SUCH")
    with pytest.raises(ConfigError):
        DetectorConfig(min_probability=1.5)
    with pytest.raises(ConfigError):
        DetectorConfig(corner_refinement="harris")


def test_other_dictionary():
    cfg = DetectorConfig(marker_size=SIZE, dictionary="DICT_4X4_50")
    bitmap, side_px = tag_image.tag_bitmap("DICT_4X4_50", 5, cell_px=20, margin_cells=2)
    image = np.full((HEIGHT, WIDTH), 128, np.uint8)
    image[100:100 + bitmap.shape[0], 200:200 + bitmap.shape[1]] = bitmap
    dets = TagDetector(cfg).detect(image, K)
    assert [d.id for d in dets] == [5]
    # the 36h11 detector does not see it
    assert TagDetector().detect(image, K) == []


# --- the node's parameters and camera model (ROS layer, no roscore needed) -----------------

def test_node_parameters_map_onto_the_detector():
    from autocharge.ros.detector_node import DetectorParams
    p = DetectorParams(marker_size=16, max_new_marker_error=0.1, output_frame="/camera_link")
    core = DetectorConfig(max_track_error=0.25, **p.core())
    assert core.marker_size == pytest.approx(0.16)                # [cm] -> [m]
    assert core.max_border_error_rate == pytest.approx(0.1)
    assert core.max_track_error == pytest.approx(0.25)
    assert p.output_frame == "camera_link"                         # tf2 frames have no "/"
    for bad in ({"marker_size": 0}, {"max_frequency": 0.0}, {"publish_ambiguous": "yes"},
                {"max_new_marker_error": 1.5}):
        with pytest.raises(ConfigError):
            DetectorParams(**bad)
    for bad in ({"dictionary": "DICT_NONE"}, {"max_track_error": 2.0},
                {"corner_refinement": "none"}, {"min_probability": 0.2}):
        with pytest.raises(ConfigError):
            DetectorConfig(**bad)


def test_camera_info_checks():
    from sensor_msgs.msg import CameraInfo
    from autocharge.ros.detector_node import camera_from_info
    info = CameraInfo(width=WIDTH, height=HEIGHT, distortion_model="plumb_bob", D=[0.0] * 5,
                      K=K.ravel().tolist())
    k, d, w, h = camera_from_info(info)
    assert np.array_equal(k, K) and (w, h) == (WIDTH, HEIGHT) and d.size == 5
    with pytest.raises(ValueError):
        camera_from_info(CameraInfo(width=WIDTH, height=HEIGHT))   # uncalibrated: K all 0
    with pytest.raises(ValueError):
        camera_from_info(CameraInfo(width=WIDTH, height=HEIGHT, distortion_model="equidistant",
                                    D=[0.1, 0, 0, 0], K=K.ravel().tolist()))


# --- yaw from the edges' lengths (DetectorConfig.tilt_from_edges) ------------------------------
FX_ERROR = 0.007                    # [-] the lens's fx is this much off camera_info's
DOCK_DISTANCE = 0.25                # [m]
IPPE_BIAS_MIN = math.radians(1.0)   # [rad] IPPE's yaw is off by more than this (the finding)
EDGE_YAW_TOL = math.radians(0.2)    # [rad] the edge yaw under that fx error
EXACT_K_TOL = math.radians(0.05)    # [rad] both yaws with the exact K
NOISE_PX = 0.05                     # [px] corner noise of the noise test
EDGE_YAW_NOISE_MAX = math.radians(0.6)  # [rad] std of the edge yaw under NOISE_PX at 1 m:
#   edge 83 px, length noise 0.07 px, the ratio's 0.1 px / 83 px = 0.12 % -> z_l - z_r
#   1.2 mm of the 0.15 m edge -> 0.46 deg (measured 0.47; IPPE's own yaw: 1.9)


def lens(fx_error):
    """A lens's K: camera_info's K with fx off by ``fx_error`` [-], fy exact."""
    k_lens = K.copy()
    k_lens[0, 0] *= 1.0 + fx_error
    return k_lens


def yaw_pair(true_yaw, k_lens, distance=DOCK_DISTANCE, noise=0.0, seed=0):
    """(IPPE yaw, edge yaw) [rad] of a tag at ``distance`` [m] turned by ``true_yaw`` [rad],
    its exact corners projected with ``k_lens`` (plus gaussian ``noise`` [px]) and given to
    the detector with K."""
    corners = project(tag_pose(distance, true_yaw), tag_image.tag_corners(SIZE), k_lens)
    corners = corners + np.random.default_rng(seed).normal(0.0, noise, corners.shape)
    out = []
    for on in (False, True):
        det = TagDetector(DetectorConfig(tilt_from_edges=on)).pose_from_corners(3, corners, K)
        out.append(yaw_of(det.T_best))
    return out


# A lens fx larger than K's makes the image wider: IPPE explains it as less foreshortening and
# flattens a 2 deg yaw to 0 (head-on it has nothing to flatten); a smaller one as a yaw of
# acos(1 - 0.007) = 6.8 deg, either sign
@pytest.mark.parametrize("fx_sign, yaw_deg, ippe_biased", [(1, 0.0, False), (1, 2.0, True),
                                                          (-1, 0.0, True), (-1, 2.0, True)])
def test_edge_yaw_is_robust_to_an_fx_error(fx_sign, yaw_deg, ippe_biased):
    ippe, edge = yaw_pair(math.radians(yaw_deg), lens(fx_sign * FX_ERROR))
    assert (abs(ippe - math.radians(yaw_deg)) > IPPE_BIAS_MIN) == ippe_biased
    assert abs(edge - math.radians(yaw_deg)) < EDGE_YAW_TOL


@pytest.mark.parametrize("yaw_deg", [0.0, 2.0, -20.0])
def test_edge_yaw_agrees_with_ippe_for_the_exact_k(yaw_deg):
    ippe, edge = yaw_pair(math.radians(yaw_deg), K)
    assert abs(ippe - math.radians(yaw_deg)) < EXACT_K_TOL
    assert abs(edge - math.radians(yaw_deg)) < EXACT_K_TOL


def test_edge_yaw_keeps_the_tilt_of_the_vertical_axis():
    t = tag_pose(0.5, math.radians(10.0))
    tilt = cv2.Rodrigues(np.array([math.radians(8.0), 0.0, math.radians(3.0)]))[0]
    t[:3, :3] = tilt @ t[:3, :3]                # pitched and rolled in the optical frame
    corners = project(t, tag_image.tag_corners(SIZE))
    det = TagDetector(DetectorConfig(tilt_from_edges=True)).pose_from_corners(3, corners, K)
    assert rotation_angle(det.T_best[:3, :3], t[:3, :3]) < EXACT_K_TOL


def test_edge_yaw_noise_is_bounded():
    yaws = [yaw_pair(0.0, K, distance=1.0, noise=NOISE_PX, seed=s)[1] for s in range(200)]
    assert np.std(yaws) < EDGE_YAW_NOISE_MAX
    assert abs(np.mean(yaws)) < EDGE_YAW_NOISE_MAX / 3.0


# --- the reprojection gate relative to the tag's image (DetectorConfig.max_reprojection_ratio) --
ASPECT_ERROR = 0.017              # [-] the lens's fx this much off camera_info's, fy exact
RATIO_GATE = 0.03                 # [-] sim_docking.launch's max_reprojection_ratio
NEAR_DOCK = 0.25                  # [m] the tag's distance near the end of a docking
NEAR_DOCK_POSITION_TOL = 0.005    # [m] the position under that aspect error (measured 4 mm)


def aspect_corners(distance, yaw_deg):
    return project(tag_pose(distance, math.radians(yaw_deg)), tag_image.tag_corners(SIZE),
                   lens(ASPECT_ERROR))


def test_ratio_gate_keeps_a_near_tag_seen_through_an_aspect_error():
    # 1.7 % aspect error at 0.25 m: the corners fit no square within 1.5 px (6.5 px measured);
    # the ratio gate (3 % of the 330 px edge = 10 px) keeps the pose
    corners = aspect_corners(NEAR_DOCK, 10.0)
    px_only = TagDetector(DetectorConfig(tilt_from_edges=True)).pose_from_corners(3, corners, K)
    assert not px_only.ok and "reprojection" in px_only.reason
    ratio = TagDetector(DetectorConfig(tilt_from_edges=True, max_reprojection_ratio=RATIO_GATE)
                        ).pose_from_corners(3, corners, K)
    assert ratio.ok, ratio.reason
    truth = tag_pose(NEAR_DOCK, math.radians(10.0))
    assert np.linalg.norm(ratio.T_best[:3, 3] - truth[:3, 3]) < NEAR_DOCK_POSITION_TOL


def test_ratio_gate_still_rejects_a_broken_corner_far_away():
    # at 1 m the edge is 83 px and the gate max(1.5, 0.03 * edge) about 3 px: a corner pulled
    # 30 px out (RMS 6 px) stays rejected. The price of the ratio: a corner pulled 15 px
    # (RMS 2.8 px) passes it, as an ambiguous pose, which the px gate alone rejects
    corners = project(tag_pose(1.0, 0.2), tag_image.tag_corners(SIZE))
    corners[2] += (30.0, 20.0)
    det = TagDetector(DetectorConfig(max_reprojection_ratio=RATIO_GATE)).pose_from_corners(
        0, corners, K)
    assert not det.ok and "reprojection" in det.reason
    gate = float(det.reason.split("> ")[1].split(" px")[0])
    assert 2.5 < gate < 3.5


# --- the edges' tilt makes an aspect error's mirror pair one pose -----------------------------
def test_edge_tilt_makes_a_head_on_aspect_error_confident():
    # head-on at 0.25 m through a lens 1.7 % wider than K: IPPE's two solutions are tilted
    # about 10 deg either way (21 deg apart), equally likely; the edges say 0 for both
    corners = aspect_corners(NEAR_DOCK, 0.0)
    ippe = TagDetector(DetectorConfig(max_reprojection_ratio=RATIO_GATE)).pose_from_corners(
        3, corners, K)
    assert ippe.ambiguous and ippe.flip_angle > math.radians(15.0)
    edges = TagDetector(DetectorConfig(max_reprojection_ratio=RATIO_GATE, tilt_from_edges=True)
                        ).pose_from_corners(3, corners, K)
    assert edges.ok, edges.reason
    assert rotation_angle(edges.T_best[:3, :3], tag_pose(NEAR_DOCK, 0.0)[:3, :3]) < EXACT_K_TOL


def test_edge_tilt_leaves_a_true_mirror_pair_ambiguous():
    # the affine rectangle: the edges (no perspective: 0) contradict both +-30 deg solutions by
    # more than edge_rotation's max_turn, so nothing is turned and the pair stays ambiguous
    det = TagDetector(DetectorConfig(tilt_from_edges=True)).detect(mirror_image(), K)[0]
    assert det.ambiguous and not det.ok
