"""The simulated camera: intrinsics against the rendering, the tag as printed, solvePnP accuracy,
pixel noise. Ground truth comes from the world's link poses, never from the detector."""
import math

import cv2
import numpy as np
import pybullet as p
import pytest

from autocharge import geometry as g
from autocharge.perception import tag_image
from autocharge.docking.database import Dock
from autocharge.robot_model import package_robot
from autocharge.sim.camera import camera_matrix

PIXEL_TOL = 0.5            # [px] K projection vs rendered point or tag corner (spec: 1 px)
FAST_PIXEL_TOL = 0.1       # [px] the fast renderer: K vs the rendered patch's centroid
PNP_POSITION_TOL = {1.0: 0.01, 2.0: 0.05}   # [m] by distance [m]: corner quantisation grows
PNP_ROTATION_TOL = {1.0: 3.0, 2.0: 4.0}     # [deg]
NOISE_STDDEV = 0.007       # Gazebo's meaning: on the 0..1 scale
NOISE_TOL = 0.1            # relative error of the measured pixel stddev
CAMERA_X = package_robot().camera_x  # [m] camera_link_optical ahead of base_link (the URDF's)
TAG_FACE_X = Dock().x      # [m] world x of the tag (the world's default station)
HAIR = 0.0005              # [m] the picture is drawn this far in front of the tag frame


def base_x_for(distance):
    """base_link x [m] that puts the optical centre ``distance`` [m] in front of the tag."""
    return TAG_FACE_X - distance - CAMERA_X


def detect(rgb):
    """(corners (4, 2) [px] in cv2.aruco's order TL, TR, BR, BL, id) of the one marker seen."""
    prm = cv2.aruco.DetectorParameters()
    prm.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    det = cv2.aruco.ArucoDetector(tag_image.dictionary(tag_image.DEFAULT_DICTIONARY), prm)
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    corners, ids, _ = det.detectMarkers(gray)
    assert ids is not None and len(ids) == 1, "expected exactly one marker, got %s" % (ids,)
    # pitfall: exact integer corners make IPPE return NaN; refine once more on the edges
    c = cv2.cornerSubPix(gray, corners[0].reshape(-1, 1, 2).astype(np.float32), (3, 3), (-1, -1),
                         (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 0.001))
    return c.reshape(4, 2).astype(np.float64), int(np.asarray(ids).ravel()[0])


def solve_pnp(k, corners):
    """(rvec, tvec [m]) of the 0.15 m tag by IPPE_SQUARE. The camera is at the tag's height, so
    the corners are often exactly symmetric about a horizontal line, and OpenCV's IPPE_SQUARE
    then returns NaN (notes pitfall 7): a 1e-6 px nudge removes the degeneracy."""
    for nudge in (0.0, 1e-6):
        ok, rvec, tvec = cv2.solvePnP(tag_image.tag_corners(0.15), corners + nudge, k, np.zeros(5),
                                      flags=cv2.SOLVEPNP_IPPE_SQUARE)
        if ok and g.all_finite(rvec, tvec):
            return rvec, tvec
    raise AssertionError("solvePnP found no pose for corners %s" % (corners.tolist(),))


def true_tag_in_camera(world):
    """T_optical_picture: the tag frame as drawn (HAIR in front of the face), in the camera."""
    picture = g.transform((0, 0, HAIR), (0, 0, 0, 1))
    return g.invert(world.camera_pose()) @ world.tag_pose() @ picture


def project(k, t_cam_points, points):
    pc = (t_cam_points @ np.c_[points, np.ones(len(points))].T)[:3]
    return (k @ (pc / pc[2]))[:2].T


def test_camera_matrix_by_hand():
    f = 320.0 / math.tan(math.radians(30))  # 554.26 px
    k = camera_matrix(640, 480, math.radians(60), "pybullet")
    assert k == pytest.approx(np.array([[f, 0, 320.0], [0, f, 239.0], [0, 0, 1]]), abs=1e-9)
    k = camera_matrix(640, 480, math.radians(60), "fast")  # OpenCV's centre: (W - 1) / 2
    assert k == pytest.approx(np.array([[f, 0, 319.5], [0, f, 239.5], [0, 0, 1]]), abs=1e-9)


@pytest.mark.parametrize("size", [(640, 480), (320, 240), (641, 481)])
def test_fast_renderer_draws_points_where_k_says(make_world, size):
    """A small square patch facing the camera (its image is then an exact affine square, whose
    centroid is the projection of its centre) at known optical-frame points: the centroid of the
    rendered change, weighted by coverage, is where K puts the centre, to a tenth of a pixel."""
    world = make_world(start_x=-2.5, camera_width=size[0], camera_height=size[1],
                       camera_renderer="fast")
    t_world_cam = world.camera_pose()

    def patch(q, half, rgba):  # a box centred at q (optical frame [m]), its face normal along z
        box = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba,
                                  physicsClientId=world.client)
        pose = t_world_cam @ g.transform(q, (0, 0, 0, 1))
        p.createMultiBody(0, -1, box, basePosition=pose[:3, 3].tolist(),
                          baseOrientation=list(g.matrix_to_quaternion(pose[:3, :3])),
                          physicsClientId=world.client)

    patch((0.0, 0.0, 1.5), (2.0, 2.0, 0.005), (1, 1, 1, 1))  # a uniform white backdrop
    before = world.render().astype(float)
    points = [(0.0, 0.0, 1.0), (0.2013, 0.0517, 1.0), (-0.3071, -0.1529, 1.2), (0.2542, -0.1,
                                                                                 0.8)]
    for q in points:
        patch(q, (0.01, 0.01, 0.00005), (1, 0, 0, 1))  # 0.02 m square, 0.1 mm thick
        change = np.abs(world.render().astype(float) - before).sum(axis=2)
        before = world.render().astype(float)
        ys, xs = np.nonzero(change)
        w = change[ys, xs]
        centroid = np.array([np.sum(w * xs), np.sum(w * ys)]) / np.sum(w)
        expected = (world.K @ np.array(q) / q[2])[:2]
        assert np.linalg.norm(centroid - expected) < FAST_PIXEL_TOL, (q, centroid, expected)


@pytest.mark.parametrize("size", [(640, 480), (320, 240)])
def test_world_points_project_where_k_says(make_world, size):
    world = make_world(start_x=-2.5, camera_width=size[0], camera_height=size[1],
                       camera_renderer="pybullet")
    t_world_cam = world.camera_pose()
    # points in the optical frame (x right, y down, z forward) [m]; all above the floor
    points = [(0.0, 0.0, 1.0), (0.2, 0.05, 1.0), (-0.3, -0.15, 1.2), (0.25, -0.2, 0.8)]
    red = p.createVisualShape(p.GEOM_SPHERE, radius=0.006, rgbaColor=[1, 0, 0, 1],
                              physicsClientId=world.client)
    for q in points:
        pos = (t_world_cam @ np.array(q + (1.0,)))[:3]
        p.createMultiBody(0, -1, red, basePosition=pos.tolist(), physicsClientId=world.client)
    img = world.render().astype(int)
    mask = ((img[:, :, 0] > 150) & (img[:, :, 1] < 80)).astype(np.uint8)
    n, labels = cv2.connectedComponents(mask)
    centroids = [np.argwhere(labels == i)[:, ::-1].mean(axis=0) for i in range(1, n)]
    assert len(centroids) == len(points)
    for q in points:
        expected = (world.K @ np.array(q) / q[2])[:2]
        assert min(np.linalg.norm(c - expected) for c in centroids) < PIXEL_TOL


@pytest.mark.parametrize("renderer", ["fast", "pybullet"])
def test_tag_appears_as_printed_head_on(make_world, renderer):
    """id 0, with cv2.aruco's corner 0 (the printed image's top-left) at the top-left: neither
    mirrored nor rotated, and every corner where K puts the tag's true corner."""
    world = make_world(start_x=base_x_for(1.0), camera_renderer=renderer)
    corners, marker_id = detect(world.render())
    assert marker_id == tag_image.DEFAULT_ID
    expected = project(world.K, true_tag_in_camera(world), tag_image.tag_corners(0.15))
    assert np.all(np.linalg.norm(corners - expected, axis=1) < PIXEL_TOL)
    tl, tr, br, bl = corners
    assert tl[0] < tr[0] and bl[0] < br[0] and tl[1] < bl[1] and tr[1] < br[1]


@pytest.mark.parametrize("distance, y, yaw, noise", [
    (1.0, 0.0, 0.0, NOISE_STDDEV),  # head-on, noisy
    (1.0, 0.2, -0.15, 0.0),
    (2.0, 0.0, 0.0, 0.0),           # head-on: the worst case of corner quantisation
    (2.0, 0.4, -0.15, NOISE_STDDEV),
])
def test_solvepnp_pose_matches_ground_truth(make_world, distance, y, yaw, noise):
    """TinyRenderer's hard-edged frames with cv2's sub-pixel corners (the fast renderer's
    frames are checked against an independent rendering in test_fast_camera_accuracy.py:
    cv2's corners on smooth edges are biased, which is the detector's business)."""
    world = make_world(start_x=base_x_for(distance), start_y=y, start_yaw=yaw,
                       camera_noise_stddev=noise, camera_renderer="pybullet")
    corners, _ = detect(world.render())
    rvec, tvec = solve_pnp(world.K, corners)
    truth = true_tag_in_camera(world)
    assert np.linalg.norm(tvec.ravel() - truth[:3, 3]) < PNP_POSITION_TOL[distance]
    r_err = cv2.Rodrigues(rvec)[0].T @ truth[:3, :3]
    angle = math.degrees(math.acos(min(1.0, max(-1.0, (np.trace(r_err) - 1) / 2))))
    assert angle < PNP_ROTATION_TOL[distance]


def test_pixel_noise_has_the_configured_stddev(make_world):
    clean = make_world(start_x=-2.5).render().astype(float)
    noisy_world = make_world(start_x=-2.5, camera_noise_stddev=NOISE_STDDEV, seed=3)
    noisy = noisy_world.render().astype(float)
    # mid-grey pixels only (clipping at 0 and 255 shrinks the spread)
    grey = (clean > 40) & (clean < 215)
    measured = np.std((noisy - clean)[grey]) / 255.0
    assert measured == pytest.approx(NOISE_STDDEV, rel=NOISE_TOL)
    # same seed, same noise: runs repeat exactly
    again = make_world(start_x=-2.5, camera_noise_stddev=NOISE_STDDEV, seed=3).render()
    assert np.array_equal(again, noisy.astype(np.uint8))


def test_image_is_rgb_of_the_configured_size(make_world):
    img = make_world(start_x=-2.5, camera_width=320, camera_height=240).render()
    assert img.shape == (240, 320, 3) and img.dtype == np.uint8
    # the floor is grey and the wall beige (red > blue): channels are in RGB order
    wall = img[60, 160].astype(int)
    assert wall[0] > wall[2] + 10
