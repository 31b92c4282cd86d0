"""autocharge.testing.synthetic: the rendered tag against the homography, computed by hand."""
import math

import cv2
import numpy as np
import pytest

from autocharge.testing import synthetic
from autocharge.perception import tag_image

K = synthetic.camera_matrix()
SIZE = tag_image.DEFAULT_SIZE                   # [m]
BLACK, WHITE = 26 / 255.0, 230 / 255.0          # [0, 1] levels exact in 8 bits
SS = 8                                          # supersampling
# A pixel's ink coverage is counted in 1/SS^2 steps; an edge crossing a pixel moves it by at
# most 1/(2 SS) of the pixel, plus 8-bit rounding of the value (0.5 of 255 levels)
COVERAGE_TOL = 1.0 / (2 * SS) + 0.5 / (255.0 * (WHITE - BLACK))   # [-] of one pixel
AREA_TOL = 0.002                    # [-] relative: total ink against the projected cells
CENTROID_TOL = 0.02                 # [px] ink centroid against the projected cells'
INSIDE_MARGIN = 0.75                # [px] pixels this far from an edge are pure ink or paper
LEVEL_TOL = 1                       # [levels of 255] pure levels after rounding
NOISE_TOL = 0.05                    # [-] relative: measured noise stddev against the asked


def render(t, **kw):
    """render_tag with BLACK and WHITE (exact in 8 bits, so pure pixels count exactly)."""
    return synthetic.render_tag(t, K, black=BLACK, white=WHITE, **kw)


def coverage(image):
    """Ink fraction [-] per pixel of an image rendered on a white background."""
    return (WHITE * 255.0 - image.astype(float)) / ((WHITE - BLACK) * 255.0)


def centroid(ink):
    """Ink-weighted mean pixel (u, v) [px]."""
    vs, us = np.mgrid[0:ink.shape[0], 0:ink.shape[1]]
    return np.array([(ink * us).sum(), (ink * vs).sum()]) / ink.sum()


def shoelace(poly):
    """(area [px^2], centroid [px]) of a simple polygon."""
    x, y = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2.0
    return abs(area), np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6 * area)


def black_cells_px(t):
    """Image quadrilaterals [px] of the tag's black cells (tag_image's grid, margin included)."""
    grid = tag_image.tag_cells()
    cell = SIZE / tag_image.cells(tag_image.DEFAULT_DICTIONARY)
    half = grid.shape[0] * cell / 2.0
    quads = []
    for r, c in zip(*np.nonzero(grid)):
        x0, y0 = -half + c * cell, half - r * cell          # tag frame: y up, row 0 at the top
        quads.append(synthetic.project(t, K, [[x0, y0, 0], [x0 + cell, y0, 0],
                                              [x0 + cell, y0 - cell, 0], [x0, y0 - cell, 0]]))
    return quads


def test_default_camera():
    # 60 deg across 640 px: f = 320 / tan(30 deg); pixel centres at integers: cx = 319.5
    assert K[0, 0] == pytest.approx(554.2563, abs=1e-4)
    assert K[1, 1] == K[0, 0]
    assert (K[0, 2], K[1, 2]) == (319.5, 239.5)


def test_tag_pose_axes():
    t = synthetic.tag_pose(0.1, -0.2, 2.0)
    assert np.allclose(t[:3, :3], np.diag([1.0, -1.0, -1.0]))   # x right, y up, z to the camera
    assert np.allclose(t[:3, 3], [0.1, -0.2, 2.0])
    # yaw +30 deg: the face normal (tag z) turns towards optical +x
    n = synthetic.tag_pose(0.0, 0.0, 1.0, yaw=math.radians(30.0))[:3, 2]
    assert np.allclose(n, [0.5, 0.0, -math.cos(math.radians(30.0))])


def test_edges_fall_where_the_homography_puts_them():
    # Square on: the black square spans 120 px at z = f * size / 120; its top-left corner at
    # (100.25, 50.625) [px]. So pixel column 100 (covering 99.5..100.5) is 0.25 ink, column
    # 220 (the right edge at 220.25) 0.75, row 51 (the top edge at 50.625) 0.875, row 171
    # (170.5..171.5, the bottom edge at 170.625) 0.125.
    z = K[0, 0] * SIZE / 120.0
    u0, v0 = 100.25, 50.625
    x = (u0 + 60.0 - K[0, 2]) * z / K[0, 0]
    y = (v0 + 60.0 - K[1, 2]) * z / K[1, 1]
    t = synthetic.tag_pose(x, y, z)
    assert np.allclose(synthetic.tag_corners_px(t, K),
                       [[u0, v0], [u0 + 120, v0], [u0 + 120, v0 + 120], [u0, v0 + 120]])
    ink = coverage(render(t, background=WHITE, supersampling=SS))
    rows = slice(70, 150)          # along the left and right edges, away from the corners
    cols = slice(120, 200)
    assert np.all(np.abs(ink[rows, 100] - 0.25) <= COVERAGE_TOL)
    assert np.all(np.abs(ink[rows, 220] - 0.75) <= COVERAGE_TOL)
    assert np.all(np.abs(ink[51, cols] - 0.875) <= COVERAGE_TOL)
    assert np.all(np.abs(ink[171, cols] - 0.125) <= COVERAGE_TOL)
    # just outside: paper; just inside: the black border (one cell = 15 px)
    assert np.all(np.abs(ink[rows, 99]) <= COVERAGE_TOL)
    assert np.all(np.abs(ink[rows, 101:114] - 1.0) <= COVERAGE_TOL)


@pytest.mark.parametrize("pose", [(0.1, 0.05, 0.8, 40.0, 0.0), (-0.3, 0.1, 1.5, -55.0, 20.0),
                                  (0.0, 0.0, 3.0, 10.0, -30.0)])
def test_ink_area_and_centroid_match_the_projected_cells(pose):
    x, y, z, yaw, pitch = pose
    t = synthetic.tag_pose(x, y, z, math.radians(yaw), math.radians(pitch))
    ink = coverage(render(t, background=WHITE, supersampling=SS))
    parts = [shoelace(q) for q in black_cells_px(t)]
    area = sum(a for a, _ in parts)
    expected = sum(a * c for a, c in parts) / area
    assert ink.sum() == pytest.approx(area, rel=AREA_TOL)
    assert np.allclose(centroid(ink), expected, atol=CENTROID_TOL)


def test_black_border_and_margin_are_pure_away_from_the_edges():
    t = synthetic.tag_pose(-0.1, 0.05, 0.7, math.radians(50.0), math.radians(-15.0))
    image = render(t)
    n = tag_image.cells(tag_image.DEFAULT_DICTIONARY)
    outer = synthetic.tag_corners_px(t, K).astype(np.float32)
    inner = synthetic.tag_corners_px(t, K, SIZE * (n - 2) / n).astype(np.float32)
    picture = synthetic.tag_corners_px(t, K, tag_image.physical_size(SIZE)).astype(np.float32)

    def dist(poly, u, v):    # > 0 inside
        return cv2.pointPolygonTest(poly.reshape(-1, 1, 2), (float(u), float(v)), True)
    ring = paper = 0
    for v in range(int(picture[:, 1].min()), int(picture[:, 1].max()) + 1):
        for u in range(int(picture[:, 0].min()), int(picture[:, 0].max()) + 1):
            d_out, d_in, d_pic = dist(outer, u, v), dist(inner, u, v), dist(picture, u, v)
            if d_out > INSIDE_MARGIN and d_in < -INSIDE_MARGIN:
                ring += 1
                assert abs(int(image[v, u]) - 255 * BLACK) <= LEVEL_TOL, (u, v)
            elif d_out < -INSIDE_MARGIN and d_pic > INSIDE_MARGIN:
                paper += 1
                assert abs(int(image[v, u]) - 255 * WHITE) <= LEVEL_TOL, (u, v)
            elif d_pic < -INSIDE_MARGIN:
                assert abs(int(image[v, u]) - 255 * 0.55) <= LEVEL_TOL, (u, v)
    assert ring > 1000 and paper > 1000       # the test looked at enough pixels


def test_noise_is_seeded_and_of_the_asked_size():
    t = synthetic.tag_pose(0.0, 0.0, 2.0)
    a = synthetic.render_tag(t, K, noise_stddev=0.02, seed=4)
    assert np.array_equal(a, synthetic.render_tag(t, K, noise_stddev=0.02, seed=4))
    assert not np.array_equal(a, synthetic.render_tag(t, K, noise_stddev=0.02, seed=5))
    flat = a[:100, :].astype(float)             # background only
    assert flat.std() == pytest.approx(0.02 * 255, rel=NOISE_TOL)
    assert flat.mean() == pytest.approx(0.55 * 255, abs=0.5)


def test_blur_keeps_the_ink_and_softens_the_edges():
    t = synthetic.tag_pose(0.05, 0.0, 1.0, math.radians(20.0))
    sharp = coverage(render(t, background=WHITE))
    soft = coverage(render(t, background=WHITE, blur_sigma=1.0))
    assert soft.sum() == pytest.approx(sharp.sum(), rel=AREA_TOL)
    assert np.allclose(centroid(soft), centroid(sharp), atol=CENTROID_TOL)
    # the steepest step across an edge drops (1 px sigma spreads a full step over ~2.5 px)
    assert np.abs(np.diff(soft, axis=1)).max() < 0.5 * np.abs(np.diff(sharp, axis=1)).max()


def test_tag_at_or_beyond_the_border():
    # half the tag out of the image on the left: drawn where it is, no error
    t = synthetic.tag_pose(-0.55, 0.0, 1.0)
    image = synthetic.render_tag(t, K)
    assert not synthetic.in_view(t, K)
    assert image[:, 0].min() <= 255 * BLACK + LEVEL_TOL
    # the square and one cell of margin just inside the image, or 0.01 px over its left edge
    half = tag_image.physical_size(SIZE) / 2.0                      # [m] with the margin
    for excess, inside in ((-0.01, True), (0.01, False)):
        x = (-0.5 - excess - K[0, 2]) / K[0, 0] * 1.0 + half          # z = 1 m
        assert synthetic.in_view(synthetic.tag_pose(x, 0.0, 1.0), K) == inside
    # entirely outside: only background
    far_out = synthetic.render_tag(synthetic.tag_pose(3.0, 0.0, 1.0), K)
    assert np.all(far_out == round(0.55 * 255))


def test_options_and_errors():
    t = synthetic.tag_pose(0.0, 0.0, 1.0)
    gray = synthetic.render_tag(t, K)
    rgb = synthetic.render_tag(t, K, rgb=True)
    assert rgb.shape == (480, 640, 3) and all(np.array_equal(rgb[..., i], gray) for i in range(3))
    bg = np.zeros((480, 640), np.uint8)
    on_black = synthetic.render_tag(t, K, background=bg)
    assert on_black[0, 0] == 0 and on_black[240, 320] == gray[240, 320]
    two = synthetic.render_tags([(synthetic.tag_pose(-0.3, 0, 1.5), 1),
                                 (synthetic.tag_pose(0.3, 0, 1.5), 2)], K)
    assert two.shape == (480, 640)
    with pytest.raises(ValueError):
        synthetic.render_tag(synthetic.tag_pose(0.0, 0.0, -1.0), K)    # behind the camera
    with pytest.raises(ValueError):
        synthetic.render_tag(t, K, background=np.zeros((10, 10)))
