"""Test images of a printed tag at a known pose, made independently of the simulation.

The tag picture is autocharge.perception.tag_image's (the marker's cells plus a white margin of one cell),
as printed: a flat sheet. A pinhole camera ``K`` sees it at the pose ``T_optical_tag``; the
picture is mapped into the image by the exact plane-to-image homography, sampled
``supersampling`` x ``supersampling`` times per pixel (nearest cell, so every sample is exactly
black, white or background) and box-filtered down: each pixel is the area average of what it
sees, as a camera's pixel integrates light. Then optional gaussian blur (optics, focus) and
seeded gaussian sensor noise, and rounding to 8 bits.

Frames: tag frame = ar_track_alvar's (origin at the centre of the black square, x right, y up,
z out of the printed face); optical frame z forward, x right, y down. Pixel centres are at
integer coordinates (OpenCV's convention), so the default camera has cx = (W - 1) / 2.

Intensities are fractions of full scale [0, 1] (0 = 0, 1 = 255 in the uint8 image).

    K = synthetic.camera_matrix()                       # 640x480, 60 deg horizontal FOV
    T = synthetic.tag_pose(0.2, 0.0, 1.5, yaw=math.radians(30))
    image = synthetic.render_tag(T, K, noise_stddev=0.01, seed=3)
    truth = synthetic.tag_corners_px(T, K)              # 4x2 [px] TL, TR, BR, BL
"""
import math

import cv2
import numpy as np

from autocharge.perception import tag_image

WIDTH, HEIGHT = 640, 480           # [px] default image
HFOV = math.radians(60.0)          # [rad] default horizontal field of view
# The image variants the detector is scored on (render_tag arguments): a clean camera, sensor
# noise (2.5 levels of 255), slight defocus with a little noise
VARIANTS = {"clean": {}, "noise": {"noise_stddev": 0.01},
            "blur": {"blur_sigma": 0.7, "noise_stddev": 0.004}}
# sample labels of the supersampled canvas
_INK, _OUTSIDE, _PAPER = 0, 1, 2


def camera_matrix(width=WIDTH, height=HEIGHT, hfov=HFOV):
    """3x3 pinhole K [px] of a ``width`` x ``height`` camera with horizontal field of view
    ``hfov`` [rad], square pixels, principal point at the image centre (pixel centres at integer
    coordinates: cx = (width - 1) / 2). Default: fx = fy = 554.2563 px, cx = 319.5, cy = 239.5."""
    f = (width / 2.0) / math.tan(hfov / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def tag_pose(x, y, z, yaw=0.0, pitch=0.0):
    """4x4 T_optical_tag of a tag centred at optical (x right, y down, z ahead) [m], facing the
    camera squarely, then turned by ``yaw`` [rad] about its own y (up) axis (positive turns its
    face normal towards the image's right, +x) and ``pitch`` [rad] about its own x axis."""
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    r_yaw = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    r_pitch = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])
    t = np.eye(4)
    # facing squarely: tag x = optical x, tag y (up) = optical -y, tag z (out of the face) = -z
    t[:3, :3] = np.diag([1.0, -1.0, -1.0]) @ r_yaw @ r_pitch
    t[:3, 3] = (x, y, z)
    return t


def project(T_optical_tag, K, points):
    """Pixel coordinates (N x 2) [px] of tag-frame points (N x 3) [m]; no distortion."""
    t = np.asarray(T_optical_tag, dtype=np.float64)
    p = np.asarray(points, dtype=np.float64) @ t[:3, :3].T + t[:3, 3]
    if np.any(p[:, 2] <= 0.0):
        raise ValueError("a point of the tag is not in front of the camera (z <= 0)")
    uv = p @ np.asarray(K, dtype=np.float64).T
    return uv[:, :2] / uv[:, 2:]


def tag_corners_px(T_optical_tag, K, size=tag_image.DEFAULT_SIZE):
    """Exact image corners (4 x 2) [px] of the black square of edge ``size`` [m], in
    cv2.aruco's order TL, TR, BR, BL (the ground truth a detector's corners are scored on)."""
    return project(T_optical_tag, K, tag_image.tag_corners(size))


def in_view(T_optical_tag, K, width=WIDTH, height=HEIGHT, size=tag_image.DEFAULT_SIZE,
            dictionary=tag_image.DEFAULT_DICTIONARY, margin=1.0):
    """True when the black square and ``margin`` cells [-] of white around it project inside
    the image (pixel edges: -0.5 .. width - 0.5) and lie in front of the camera."""
    half = size / 2.0 * (1.0 + 2.0 * margin / tag_image.cells(dictionary))
    try:
        uv = project(T_optical_tag, K, tag_image.tag_corners(2.0 * half))
    except ValueError:
        return False
    return bool(np.all(uv >= -0.5) and np.all(uv[:, 0] <= width - 0.5)
                and np.all(uv[:, 1] <= height - 0.5))


def _draw(canvas, T_optical_tag, K, size, dictionary, marker_id, supersampling, black, white):
    """Paint one tag into ``canvas`` (H x W float, intensities [0, 1]) in place."""
    grid = tag_image.tag_cells(dictionary, marker_id, margin_cells=1)   # True = black
    n = grid.shape[0]
    cell = size / tag_image.cells(dictionary)        # [m]
    half = n * cell / 2.0                            # [m] half the picture, margin included
    outline = project(T_optical_tag, K, tag_image.tag_corners(2.0 * half))
    height, width = canvas.shape
    x0, y0 = np.maximum(np.floor(outline.min(axis=0) - 1.0).astype(int), 0)
    x1 = min(int(math.ceil(outline[:, 0].max() + 2.0)), width)
    y1 = min(int(math.ceil(outline[:, 1].max() + 2.0)), height)
    if x0 >= x1 or y0 >= y1:
        return                                       # the whole picture is outside the image
    s = supersampling
    # grid index (gx, gy) covers cell gx - 0.5 .. gx + 0.5 (warpPerspective's pixel centres):
    # tag plane x = (gx + 0.5) cell - half, y = half - (gy + 0.5) cell
    grid_to_plane = np.array([[cell, 0.0, 0.5 * cell - half], [0.0, -cell, half - 0.5 * cell],
                              [0.0, 0.0, 1.0]])
    t = np.asarray(T_optical_tag, dtype=np.float64)
    plane_to_image = np.asarray(K, dtype=np.float64) @ np.column_stack(
        [t[:3, 0], t[:3, 1], t[:3, 3]])
    # image pixel u is covered by canvas samples j with u = (j + 0.5) / s - 0.5 (+ ROI offset)
    image_to_canvas = np.array([[s, 0.0, (s - 1) / 2.0 - s * x0],
                                [0.0, s, (s - 1) / 2.0 - s * y0], [0.0, 0.0, 1.0]])
    hom = image_to_canvas @ plane_to_image @ grid_to_plane
    labels = np.where(grid, _INK, _PAPER).astype(np.uint8)
    samples = cv2.warpPerspective(labels, hom, ((x1 - x0) * s, (y1 - y0) * s),
                                  flags=cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT,
                                  borderValue=_OUTSIDE)
    shape = (y1 - y0, s, x1 - x0, s)
    ink = (samples == _INK).reshape(shape).sum(axis=(1, 3)) / float(s * s)
    paper = (samples == _PAPER).reshape(shape).sum(axis=(1, 3)) / float(s * s)
    roi = canvas[y0:y1, x0:x1]
    roi[...] = ink * black + paper * white + (1.0 - ink - paper) * roi


def render_tags(tags, K=None, width=WIDTH, height=HEIGHT, size=tag_image.DEFAULT_SIZE,
                dictionary=tag_image.DEFAULT_DICTIONARY, supersampling=8, background=0.55,
                black=0.1, white=0.9, noise_stddev=0.0, blur_sigma=0.0, seed=0, rgb=False):
    """Image of several tags: ``tags`` is a list of (T_optical_tag, marker_id), painted in
    order (a later tag covers an earlier one). Other arguments as render_tag."""
    k = camera_matrix(width, height) if K is None else np.asarray(K, dtype=np.float64)
    if int(supersampling) < 1:
        raise ValueError("supersampling must be >= 1, got %r" % (supersampling,))
    if np.ndim(background) == 0:
        canvas = np.full((height, width), float(background))
    else:
        bg = np.asarray(background)
        if bg.shape != (height, width):
            raise ValueError("background %s, image %dx%d" % (bg.shape, width, height))
        canvas = bg / 255.0 if bg.dtype == np.uint8 else bg.astype(np.float64)
    for t, marker_id in tags:
        _draw(canvas, t, k, size, dictionary, marker_id, int(supersampling), black, white)
    if blur_sigma > 0.0:
        # blurring the box-filtered image equals box-filtering the blurred one (both are
        # convolutions); the sampled kernel is close enough from sigma ~0.5 px on
        canvas = cv2.GaussianBlur(canvas, (0, 0), blur_sigma, borderType=cv2.BORDER_REPLICATE)
    if noise_stddev > 0.0:
        canvas = canvas + np.random.default_rng(seed).normal(0.0, noise_stddev, canvas.shape)
    image = np.clip(np.rint(canvas * 255.0), 0, 255).astype(np.uint8)
    return np.dstack([image] * 3) if rgb else image


def render_tag(T_optical_tag, K=None, width=WIDTH, height=HEIGHT, size=tag_image.DEFAULT_SIZE,
               dictionary=tag_image.DEFAULT_DICTIONARY, marker_id=0, supersampling=8,
               background=0.55, black=0.1, white=0.9, noise_stddev=0.0, blur_sigma=0.0,
               seed=0, rgb=False):
    """uint8 image (H x W gray, or H x W x 3 with ``rgb``) of one printed tag.

    T_optical_tag  4x4 pose of the tag [m] in the optical frame (see the module docstring)
    K              3x3 pinhole camera [px]; None = camera_matrix(width, height)
    width, height  [px] image size
    size           [m] edge of the black square (tag_image's and ar_track_alvar's marker size)
    dictionary, marker_id   the cv2.aruco marker (tag_image.tag_cells, one cell white margin)
    supersampling  [-] samples per pixel along each axis (>= 8 keeps edges within 1/16 px)
    background     [0, 1] gray level around the tag, or an H x W array (uint8, or float [0, 1])
    black, white   [0, 1] levels of the ink and the paper
    noise_stddev   [0, 1] standard deviation of additive gaussian sensor noise (0.01 = 2.55
                   levels of 255), drawn from numpy's default_rng(seed)
    blur_sigma     [px] standard deviation of a gaussian blur (0 = none)
    The ground truth corners are tag_corners_px(T_optical_tag, K, size). Raises ValueError
    when a corner of the picture is not in front of the camera.
    """
    return render_tags([(T_optical_tag, marker_id)], K, width, height, size, dictionary,
                       supersampling, background, black, white, noise_stddev, blur_sigma, seed,
                       rgb)


def _border_distance(T_optical_tag, K, width, height, size, dictionary):
    """Smallest distance [px] from the picture's corners (square + 1 cell) to the image edge."""
    uv = project(T_optical_tag, K, tag_image.tag_corners(tag_image.physical_size(size, dictionary)))
    return float(min((uv + 0.5).min(), (width - 0.5 - uv[:, 0]).min(),
                     (height - 0.5 - uv[:, 1]).min()))


def sample_views(count, seed=0, K=None, width=WIDTH, height=HEIGHT, size=tag_image.DEFAULT_SIZE,
                 dictionary=tag_image.DEFAULT_DICTIONARY, ranges=(0.3, 3.5),
                 max_yaw=math.radians(60.0), max_pitch=math.radians(10.0), border_share=0.25,
                 border_px=4.0):
    """``count`` random T_optical_tag (numpy default_rng(seed)) of a tag in view (in_view): range
    |t| [m] uniform in ``ranges``, anywhere in the image, turned against the line of sight by a
    yaw uniform in +-``max_yaw`` [rad] (about the tag's up axis) and a pitch uniform in
    +-``max_pitch`` [rad]. Every 1/``border_share``-th pose has the picture's white margin end
    within ``border_px`` [px] of an image edge."""
    k = camera_matrix(width, height) if K is None else np.asarray(K, dtype=np.float64)
    rng = np.random.default_rng(seed)
    k_inv = np.linalg.inv(k)
    every = int(round(1.0 / border_share)) if border_share > 0 else 0
    poses = []
    while len(poses) < count:
        at_border = every > 0 and len(poses) % every == every - 1
        r = rng.uniform(*ranges)
        ray = k_inv @ (rng.uniform(-0.5, width - 0.5), rng.uniform(-0.5, height - 0.5), 1.0)
        x, y, z = r * ray / np.linalg.norm(ray)
        # yaw relative to the line of sight: facing along the ray is yaw atan2(-x, z)
        t = tag_pose(x, y, z, rng.uniform(-max_yaw, max_yaw) + math.atan2(-x, z),
                     rng.uniform(-max_pitch, max_pitch))
        if not in_view(t, k, width, height, size, dictionary):
            continue
        if at_border and _border_distance(t, k, width, height, size, dictionary) > border_px:
            continue
        poses.append(t)
    return poses


def image_set(count, seed=0, K=None, width=WIDTH, height=HEIGHT, size=tag_image.DEFAULT_SIZE,
                **sample_args):
    """(T_optical_tag, variant name, uint8 gray image) for sample_views(count, seed, ...), the
    variants of VARIANTS in turn, each image's noise seeded by seed and its index."""
    k = camera_matrix(width, height) if K is None else np.asarray(K, dtype=np.float64)
    names = sorted(VARIANTS)
    for i, t in enumerate(sample_views(count, seed, k, width, height, size, **sample_args)):
        name = names[i % len(names)]
        yield t, name, render_tag(t, k, width, height, size, seed=seed * 100003 + i,
                                  **VARIANTS[name])


BANDS = ((0.0, 1.0), (1.0, 2.0), (2.0, 3.5))   # [m] range bands of the translation figures
MAX_CONFIDENT_ORIENTATION_ERROR = math.radians(10.0)   # [rad] a confident pose worse is wrong


def score_poses(results, bands=BANDS):
    """Figures of a detector over ``results``, a list of (T_optical_tag truth, the published
    4x4 pose or None, whether its orientation was published as confident):

    count, found [-] share with a pose; range_bias [-] median of (|t| - |t_true|) / |t_true|;
    range_error [-] median of its absolute value; translation {band: (n, median |t - t_true|
    [m])} for each range band [m] of the truth; confident [-] share with a confident pose;
    orientation_error [rad] largest rotation error of a confident pose; wrong_confident the
    confident poses more than MAX_CONFIDENT_ORIENTATION_ERROR off.
    """
    def angle(a, b):
        return math.acos(max(-1.0, min(1.0, (np.trace(a.T @ b) - 1.0) / 2.0)))

    found = [(t, e, c) for t, e, c in results if e is not None]
    ranges = np.array([np.linalg.norm(t[:3, 3]) for t, _, _ in found])
    rel = np.array([np.linalg.norm(e[:3, 3]) for _, e, _ in found]) / ranges - 1.0
    err = np.array([np.linalg.norm(e[:3, 3] - t[:3, 3]) for t, e, _ in found])
    rot = [angle(t[:3, :3], e[:3, :3]) for t, e, c in found if c]
    translation = {}
    for lo, hi in bands:
        sel = (ranges >= lo) & (ranges < hi)
        translation[(lo, hi)] = (int(sel.sum()), float(np.median(err[sel])) if sel.any()
                                 else float("nan"))
    n = max(len(results), 1)
    return {"count": len(results), "found": len(found) / n,
            "range_bias": float(np.median(rel)) if found else float("nan"),
            "range_error": float(np.median(np.abs(rel))) if found else float("nan"),
            "translation": translation, "confident": len(rot) / n,
            "orientation_error": max(rot) if rot else 0.0,
            "wrong_confident": sum(r > MAX_CONFIDENT_ORIENTATION_ERROR for r in rot)}


def format_score(score):
    """The figures of score_poses as a few lines of text."""
    lines = ["%d images: pose for %.1f %%, confident orientation for %.1f %%"
             % (score["count"], 100 * score["found"], 100 * score["confident"]),
             "range bias (median) %+.3f %%, median |range error| %.3f %%"
             % (100 * score["range_bias"], 100 * score["range_error"]),
             "translation error, median: " + ", ".join(
                 "%.1f-%.1f m %.2f mm (n=%d)" % (lo, hi, 1e3 * med, n)
                 for (lo, hi), (n, med) in sorted(score["translation"].items())),
             "confident orientation: largest error %.2f deg, %d over %.0f deg"
             % (math.degrees(score["orientation_error"]), score["wrong_confident"],
                math.degrees(MAX_CONFIDENT_ORIENTATION_ERROR))]
    return "\n".join(lines)
