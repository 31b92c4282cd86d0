"""AR tag detection and pose (the part of ar_track_alvar's ``individualMarkersNoKinect`` the
docking needs, thesis 4.2.1): find square markers in a camera image and give their pose, with a
confidence and a covariance, in the camera's optical frame.

Detection is cv2.aruco (any predefined dictionary, AprilTag 36h11 by default), told to keep
contours that reach the image border, so a tag whose white margin ends there is found too.
Corners: by default each of the black square's four edges is fitted with a line through
sub-pixel edge points (the gradient-weighted centre of the intensity step across the edge, row
by row or column by column, corner neighbourhoods left out) and adjacent lines intersected,
which is unbiased on anti-aliased and blurred images; cv2.aruco's own sub-pixel corners
(``subpix``) sit inward of the true corners and make the range long.

The pose is solvePnP's IPPE_SQUARE (general IPPE where that returns NaN), which has two
solutions for a square: the tag turned one way or the mirror way. Which one is right is weighed
on evidence: each solution's corner residuals against the corner noise (the edge fits' own
scatter over the ``corner_noise`` floor, or more when the better solution's residuals show
more), and, when given, the previous confident pose of the same tag (moved by the camera's own
motion when known). ``Detection.probability`` is the posterior
probability that the published orientation is right (within ``max_flip_angle``); under
``min_probability`` the pose is ``ambiguous``: its position is good, its rotation may be
mirrored. ``Detection.covariance`` is the pose covariance (corner noise through the projection
Jacobian, plus the other solution's weight times its offset: an ambiguous pose says so in its
orientation variance). With ``tilt_from_edges`` each of the two solutions is turned about the
tag's vertical and horizontal axes to the yaw and pitch that the ratios of its opposite edges'
lengths give (``edge_rotation``: robust to an fx/fy error, which IPPE reads as a mirror pair of
tilts) before they are weighed: solutions that differed only by such a tilt become one
confident pose; roll, position and reprojection error stay IPPE's.

Tag frame (ar_track_alvar's): origin at the tag centre, x right, y up, z out of the tag face
towards the camera. Optical frame: z forward, x right, y down.
"""
import dataclasses
import math
from typing import Optional

import cv2
import numpy as np

from autocharge import geometry
from autocharge.perception import tag_image
from autocharge.perception.corners import edge_line_corners, undistort
from autocharge.config import ConfigError, check

CORNER_REFINEMENTS = ("edge_lines", "subpix")
# [px] corner noise of corners without an edge fit to tell it, measured on the test images of
# tools/measure_detector.py (median RMS error against the truth): cv2.aruco's sub-pixel
# corners 0.24 px (with a noise under 0.15 px mirrored poses came out confident), its raw
# contour corners (used when an edge fit fails) about half a pixel
SUBPIX_CORNER_SIGMA = 0.25
RAW_CORNER_SIGMA = 0.5


class DetectionInputError(ValueError):
    """The image or the camera model cannot be used (wrong shape or type, NaN, bad K)."""


@dataclasses.dataclass
class DetectorConfig:
    """Parameters of TagDetector (units in the comments)."""
    marker_size: float = tag_image.DEFAULT_SIZE   # [m] edge of the tag's black square
    dictionary: str = tag_image.DEFAULT_DICTIONARY  # cv2.aruco dictionary name
    corner_refinement: str = "edge_lines"  # edge_lines (line fits to the border) or subpix
    #                                       (cv2.aruco's CORNER_REFINE_SUBPIX)
    max_reprojection_error: float = 1.5   # [px] RMS corner reprojection error above which no pose
    max_reprojection_ratio: float = 0.0   # [-] ... or above this share of the tag's edge in the
    #                                       image, if larger; 0 = the px gate alone
    corner_noise: float = 0.05            # [px] corner noise floor (model error: print, lens)
    #                                       added to the edge fits' own scatter
    max_flip_angle: float = 0.15          # [rad] rotation between the two IPPE solutions up to
    #                                       which they count as the same pose
    min_probability: float = 0.999        # [-] posterior probability of the orientation below
    #                                       which the pose is ambiguous
    track_sigma: float = 0.1              # [rad] spread of the orientation predicted from the
    #                                       previous confident pose of the same tag
    max_track_age: float = 0.5            # [s] previous pose older than this is not used
    max_track_error: float = 0.2          # [-] previous pose not used when the position moved
    #                                       more than this fraction of the range
    max_border_error_rate: float = 0.35   # [-] fraction of wrong border cells cv2.aruco accepts
    tilt_from_edges: bool = False         # the tag's yaw and pitch from the ratios of its
    #                                       opposite edges' lengths (robust to an fx/fy error)

    def __post_init__(self):
        self.marker_size = check("marker_size", self.marker_size, 0.0, 10.0, low_open=True)
        try:
            tag_image.dictionary(self.dictionary)
        except (ValueError, TypeError, AttributeError) as e:
            raise ConfigError("parameter dictionary: %s" % (e,))
        if self.corner_refinement not in CORNER_REFINEMENTS:
            raise ConfigError("parameter corner_refinement=%r is not one of %s"
                              % (self.corner_refinement, ", ".join(CORNER_REFINEMENTS)))
        self.max_reprojection_error = check("max_reprojection_error",
                                            self.max_reprojection_error, 0.0, low_open=True)
        self.max_reprojection_ratio = check("max_reprojection_ratio", self.max_reprojection_ratio,
                                            0.0, 1.0)
        self.corner_noise = check("corner_noise", self.corner_noise, 0.0, low_open=True)
        self.max_flip_angle = check("max_flip_angle", self.max_flip_angle, 0.0, math.pi)
        self.min_probability = check("min_probability", self.min_probability, 0.5, 1.0)
        self.track_sigma = check("track_sigma", self.track_sigma, 0.0, low_open=True)
        self.max_track_age = check("max_track_age", self.max_track_age, 0.0)
        self.max_track_error = check("max_track_error", self.max_track_error, 0.0, 1.0)
        self.max_border_error_rate = check("max_border_error_rate",
                                           self.max_border_error_rate, 0.0, 1.0)
        if not isinstance(self.tilt_from_edges, bool):
            raise ConfigError("parameter tilt_from_edges=%r is not a bool" % (self.tilt_from_edges,))


@dataclasses.dataclass
class Detection:
    """One decoded tag. ``T_best`` is its pose whenever one was found; ``T_optical_tag`` only
    when ``ok`` (the orientation is trusted too). When ``ambiguous`` the position of ``T_best``
    is good but its rotation may be the mirror one; ``covariance`` says by how much."""
    id: int
    corners: np.ndarray                   # [px] 4x2, TL, TR, BR, BL of the black square
    side: float                           # [px] shortest side of the quadrilateral
    T_best: Optional[np.ndarray] = None   # 4x4 tag -> optical frame [m], the more probable
    #                                       IPPE solution; None when no finite pose in front
    reprojection_error: float = float("nan")  # [px] RMS per coordinate, of T_best
    corner_sigma: float = float("nan")    # [px] corner noise the probability was weighed with
    flip_angle: float = float("nan")      # [rad] rotation between the two IPPE solutions
    probability: float = 0.0              # [-] posterior that T_best's orientation is right
    #                                       (within max_flip_angle)
    tracked: bool = False                 # the previous pose of this tag was used as a prior
    covariance: Optional[np.ndarray] = None  # 6x6 of (x, y, z [m], rotation about x, y, z [rad])
    #                                       in the optical frame (ROS PoseWithCovariance order)
    confidence: int = 0                   # [%] 0..100: 0 unless ok, else 100 probability fit
    ambiguous: bool = False               # the orientation is not trusted (probability low)
    reason: str = ""                      # why the pose is not ok; "" when it is

    @property
    def ok(self):
        """True when the pose passed every gate, orientation included, and may be used."""
        return self.T_best is not None and not self.reason

    @property
    def T_optical_tag(self):
        """4x4 transform mapping tag-frame points [m] into the optical frame, or None."""
        return self.T_best if self.ok else None


def to_gray(image, color="rgb"):
    """uint8 gray image from a (H, W) gray, (H, W, 3) RGB/BGR or (H, W, 4) RGBA/BGRA array of
    uint8, uint16 or float in [0, 1]. Raises DetectionInputError for anything else or NaN."""
    img = np.asarray(image) if image is not None else None
    if img is None or img.ndim not in (2, 3) or img.size == 0:
        raise DetectionInputError("image must be a non-empty HxW or HxWxC array, got %s"
                                  % (None if img is None else img.shape,))
    if img.ndim == 3 and img.shape[2] not in (1, 3, 4):
        raise DetectionInputError("image has %d channels (1, 3 or 4 expected)" % img.shape[2])
    if color not in ("rgb", "bgr"):
        raise DetectionInputError("color must be 'rgb' or 'bgr', got %r" % (color,))
    if img.dtype == np.uint16:
        img = (img >> 8).astype(np.uint8)
    elif img.dtype.kind == "f":
        if not np.all(np.isfinite(img)):
            raise DetectionInputError("image contains NaN or inf")
        img = np.clip(img * 255.0 + 0.5, 0, 255).astype(np.uint8)
    elif img.dtype != np.uint8:
        raise DetectionInputError("image dtype %s not supported (uint8, uint16, float)"
                                  % img.dtype)
    if img.ndim == 2 or img.shape[2] == 1:
        return np.ascontiguousarray(img.reshape(img.shape[:2]))
    # convert the whole buffer: cvtColor on a channel-sliced view is 40x slower
    code = {(3, "rgb"): cv2.COLOR_RGB2GRAY, (3, "bgr"): cv2.COLOR_BGR2GRAY,
            (4, "rgb"): cv2.COLOR_RGBA2GRAY, (4, "bgr"): cv2.COLOR_BGRA2GRAY}
    return cv2.cvtColor(np.ascontiguousarray(img), code[(img.shape[2], color)])


def camera_model(K, D=None):
    """(K 3x3 float64, D float64 vector) checked: finite, positive focal lengths."""
    try:
        k = np.asarray(K, dtype=np.float64).reshape(3, 3)
        d = np.zeros(5) if D is None or len(D) == 0 else np.asarray(D, dtype=np.float64).ravel()
    except (TypeError, ValueError) as e:
        raise DetectionInputError("camera model not usable: %s" % (e,))
    if not geometry.all_finite(k, d) or k[0, 0] <= 0 or k[1, 1] <= 0 or k[2, 2] != 1.0:
        raise DetectionInputError("camera matrix K=%s is not a calibrated pinhole model"
                                  % (k.ravel().tolist(),))
    if d.size not in (4, 5, 8, 12, 14):
        raise DetectionInputError("%d distortion coefficients (4, 5, 8, 12 or 14)" % d.size)
    return k, d


def rotation_angle(r_a, r_b):
    """Angle [rad] of the rotation that takes 3x3 rotation ``r_a`` to ``r_b``."""
    c = (np.trace(np.asarray(r_a).T @ np.asarray(r_b)) - 1.0) / 2.0
    return float(math.acos(max(-1.0, min(1.0, c))))


def _jacobian(rot, t, points, K):
    """8 x 6 derivative of the 4 projected corners (u0, v0, u1, ...) [px] by the pose (x, y, z
    [m], rotation [rad] about the optical axes at the tag origin), as PoseWithCovariance
    orders it: d(exp([w]) q + t) / dw = -[q]x, so a row r of d(u, v) / d(position) gives
    (q x r) for the rotation."""
    q = points @ rot.T                               # corner offsets from the tag origin
    x, y, z = (q + t).T
    qx, qy, qz = q.T
    iz = 1.0 / z
    du_dx, du_dz = K[0, 0] * iz, -K[0, 0] * x * iz * iz
    dv_dy, dv_dz = K[1, 1] * iz, -K[1, 1] * y * iz * iz
    jac = np.zeros((8, 6))
    jac[0::2, 0], jac[0::2, 2] = du_dx, du_dz
    jac[1::2, 1], jac[1::2, 2] = dv_dy, dv_dz
    jac[0::2, 3], jac[0::2, 4], jac[0::2, 5] = qy * du_dz, qz * du_dx - qx * du_dz, -qy * du_dx
    jac[1::2, 3], jac[1::2, 4], jac[1::2, 5] = qy * dv_dz - qz * dv_dy, -qx * dv_dz, qx * dv_dy
    return jac


def _rotation_vector(rot):
    """Rotation vector [rad] of a 3x3 rotation."""
    return cv2.Rodrigues(np.asarray(rot, dtype=np.float64))[0].ravel()


def _edge_ratios(xy):
    """[log(right / left edge length), log(bottom / top edge length)] of 4 corners TL, TR, BR,
    BL (any unit)."""
    return np.array([math.log(np.linalg.norm(xy[1] - xy[2]) / np.linalg.norm(xy[0] - xy[3])),
                     math.log(np.linalg.norm(xy[2] - xy[3]) / np.linalg.norm(xy[0] - xy[1]))])


def edge_rotation(rot, t, points, xy, max_turn=0.3, iterations=4):
    """The rotation ``rot`` (tag -> optical, 3x3) turned about the tag's own vertical (y) and
    horizontal (x) axes so that the pose (rotation, ``t`` [m]) predicts the measured ratios of
    the opposite edges' lengths of the corners ``xy`` (4 x 2 undistorted normalised image
    coordinates [-], TL, TR, BR, BL; ``points`` their tag-frame corners [m]); None when that
    does not converge within ``max_turn`` [rad] of ``rot``.

    Why: an edge's image length is its length over its depth, so the right/left ratio is
    z_left / z_right, and sin(yaw) = (z_left - z_right) / edge: a first-order cue to the yaw,
    the bottom/top ratio the same to the pitch, neither changed by a scale error of fx or fy
    (the same on both edges of a pair). IPPE fits all eight coordinates, and there an aspect
    error e of fx/fy, seen head-on, looks like the foreshortening of a tilt of acos(1 - e)
    (0.3 % -> 4.4 deg) either way: two mirror solutions, both half believed. The roll and the
    position stay the PnP's. Newton's method on the projected ratios (exact for any pose, not
    only the small-angle form above)."""
    target = _edge_ratios(xy)
    turn, step = np.zeros(2), 1e-4                            # [rad] about y, about x

    def turned(a):
        cy, sy, cx, sx = math.cos(a[0]), math.sin(a[0]), math.cos(a[1]), math.sin(a[1])
        return rot @ np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]]) @ np.array(
            [[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])

    def ratios(a):
        q = points @ turned(a).T + t
        return _edge_ratios(q[:, :2] / q[:, 2:])

    for _ in range(iterations):
        r0 = ratios(turn)
        jac = np.column_stack([(ratios(turn + step * e) - r0) / step for e in np.eye(2)])
        if not np.isfinite(jac).all() or abs(np.linalg.det(jac)) < 1e-12:
            return None
        turn = turn - np.linalg.solve(jac, r0 - target)
        if not np.isfinite(turn).all() or np.abs(turn).max() > max_turn:
            return None
    return turned(turn)


class TagDetector:
    """Finds tags of one dictionary and estimates their pose (see the module docstring).

    ``detect`` is the update: given the image's time ``t`` [s] it remembers each tag's last
    confident pose and weighs the next frame's two pose solutions against it."""

    def __init__(self, config=None):
        self.config = config if config is not None else DetectorConfig()
        params = tag_image.detector_parameters()
        if self.config.corner_refinement == "subpix":
            params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        params.maxErroneousBitsInBorderRate = self.config.max_border_error_rate
        # cv2.aruco drops every candidate with a contour point within 3 px of the image edge,
        # and with it a tag whose white margin reaches there. On 300 test images (a quarter
        # with the margin within 4 px of the edge) it found 77 % at 3 px, 99.7 % at 0, 96 %
        # with the image padded by 8 px of replicated edge pixels
        params.minDistanceToBorder = 0
        # adaptive thresholds with windows of 5 and 15 px instead of 3, 13 and 23: as many
        # tags found on test images (clean, noisy, low contrast, blurred, bright background;
        # more on dim ones: 198 against 78 of 300) in two thirds of the time
        params.adaptiveThreshWinSizeMin = 5
        params.adaptiveThreshWinSizeMax = 15
        params.adaptiveThreshWinSizeStep = 10
        self._find_markers = tag_image.marker_finder(self.config.dictionary, params)
        self._object = tag_image.tag_corners(self.config.marker_size).astype(np.float64)
        self._cells = tag_image.cells(self.config.dictionary)
        self._tracks = {}      # id -> (t [s], T_fixed_tag 4x4) of the last confident pose

    def reset_tracks(self):
        """Forget the previous poses (time went back: they belong to another time line)."""
        self._tracks = {}

    def detect(self, image, K, D=None, color="rgb", t=None, T_fixed_camera=None):
        """Tags in ``image`` (gray, RGB(A), or BGR(A) with color="bgr") seen by a camera of
        intrinsics ``K`` (3x3 [px]) and distortion ``D`` (OpenCV order, None for none).

        ``t`` [s], the image's time, turns on tracking: the last confident pose of a tag, at
        most max_track_age old, is a prior for its orientation. ``T_fixed_camera`` (4x4, the
        camera in a fixed frame such as odom, at ``t``) moves that prior with the camera;
        without it the camera counts as still. Returns a list of Detection, one per decoded
        tag, sorted by id. Raises DetectionInputError for an unusable image or K.
        """
        cfg = self.config
        gray = to_gray(image, color)
        k, d = camera_model(K, D)
        corners, ids, _ = self._find_markers(gray)
        if ids is None or len(ids) == 0:
            return []
        fixed_cam = np.eye(4) if T_fixed_camera is None else np.asarray(T_fixed_camera, float)
        out = []
        for marker_id, c in zip(ids.ravel(), corners):
            marker_id = int(marker_id)
            c = c.reshape(4, 2).astype(np.float64)
            sigma = SUBPIX_CORNER_SIGMA if cfg.corner_refinement == "subpix" \
                else RAW_CORNER_SIGMA
            if cfg.corner_refinement == "edge_lines":
                refined = edge_line_corners(gray, c, k, d, self._cells)
                if refined is not None:
                    c, sigma = refined
            prior = None
            track = self._tracks.get(marker_id)
            if t is not None and track is not None and 0.0 <= t - track[0] <= cfg.max_track_age:
                prior = geometry.invert(fixed_cam) @ track[1]
            det = self._pose(marker_id, c, k, d, sigma, prior)
            if t is not None and det.ok:
                self._tracks[marker_id] = (t, fixed_cam @ det.T_best)
            out.append(det)
        return sorted(out, key=lambda det: det.id)

    def _solutions(self, corners, K):
        """IPPE's solutions [(rotation 3x3, translation [m])] for undistorted corners [px];
        raises cv2.error. IPPE_SQUARE can report success with NaN for a square seen exactly
        head-on and centred on the principal point (it happens in simulation); general IPPE
        then still solves it."""
        for method in (cv2.SOLVEPNP_IPPE_SQUARE, cv2.SOLVEPNP_IPPE):
            _, rvecs, tvecs, _ = cv2.solvePnPGeneric(self._object, corners, K, None, flags=method)
            sols = [(cv2.Rodrigues(r)[0], t.ravel()) for r, t in zip(rvecs, tvecs)
                    if np.isfinite(r).all() and np.isfinite(t).all()]
            if sols:
                return sols
        return []

    def pose_from_corners(self, marker_id, corners, K, D=None, corner_sigma=None, prior=None):
        """Detection of tag ``marker_id`` from its 4 image corners [px] (TL, TR, BR, BL, as
        cv2.aruco gives them), with every gate of ``detect``. ``corner_sigma`` [px] is the
        corners' own noise (added to corner_noise), ``prior`` a predicted 4x4 T_optical_tag
        whose orientation weighs the two solutions (see the module docstring)."""
        k, d = camera_model(K, D)
        corners = np.asarray(corners, dtype=np.float64).reshape(4, 2)
        if not geometry.all_finite(corners):
            det = Detection(marker_id, corners, float("nan"))
            det.reason = "corners not finite"
            return det
        return self._pose(marker_id, corners, k, d, corner_sigma, prior)

    def _pose(self, marker_id, corners, k, d, corner_sigma, prior):
        """pose_from_corners for checked, finite corners (4 x 2 float) and camera (k, d)."""
        d_side = corners - corners[[1, 2, 3, 0]]
        det = Detection(marker_id, corners, float(np.sqrt((d_side ** 2).sum(axis=1).min())))
        ideal = undistort(corners, k, d)
        try:
            sols = self._solutions(ideal, k)
        except cv2.error as e:
            det.reason = "solvePnP failed: %s" % (str(e).strip().splitlines()[-1],)
            return det
        scored = []
        for rot, t in sols:
            proj = self._object @ rot.T + t
            if (proj[:, 2] <= 0.0).any():
                continue
            uv = proj[:, :2] / proj[:, 2:] * (k[0, 0], k[1, 1]) + k[:2, 2]
            scored.append([0.0, float(((uv - ideal) ** 2).sum()), rot, t])
        if not scored:
            det.reason = "no finite pose in front of the camera"
            return det
        if self.config.tilt_from_edges:
            # both solutions turned to the edges' tilt: when that was all that told them apart
            # (an aspect error's mirror tilt, head-on) they agree within max_flip_angle and the
            # pose is confident; edges that contradict a solution by over max_turn leave it
            xy = (ideal - k[:2, 2]) / (k[0, 0], k[1, 1])
            for s in scored:
                rot = edge_rotation(s[2], s[3], self._object, xy)
                if rot is not None:
                    s[2] = rot
        var = self._weigh(det, scored, corner_sigma, prior)
        self._choose(det, scored, var, k)
        return det

    def _weigh(self, det, scored, corner_sigma, prior):
        """Each solution's log-likelihood into scored[i][0] (scored: [0, sse [px^2], rot, t]);
        returns the corner noise variance [px^2] used."""
        cfg = self.config
        # corner noise: the edge fits' scatter over the floor, or what the better solution's
        # residuals show (8 coordinates - 6 pose parameters = 2 degrees of freedom) when that
        # is more: a corner biased by more than its scatter must not make a mirror confident
        var = max(cfg.corner_noise ** 2 + (corner_sigma or 0.0) ** 2,
                  min(s[1] for s in scored) / 2.0)                      # [px^2]
        det.corner_sigma = math.sqrt(var)
        # each solution's log-likelihood (gaussian corner noise), plus the log-prior of the
        # tracked orientation
        for s in scored:
            s[0] = -s[1] / (2.0 * var)
        if prior is not None:
            for s in scored:
                moved = np.linalg.norm(s[3] - prior[:3, 3]) / np.linalg.norm(s[3])
                if moved > cfg.max_track_error:
                    break
            else:
                det.tracked = True
                for s in scored:
                    s[0] -= rotation_angle(s[2], prior[:3, :3]) ** 2 / (2 * cfg.track_sigma ** 2)
        return var

    def _choose(self, det, scored, var, k):
        """The most likely solution into ``det``: its pose, covariance, orientation probability,
        reprojection error, and confidence or the reason it has none."""
        cfg = self.config
        scored.sort(key=lambda s: -s[0])
        log_best, sse, rot, t = scored[0]
        det.reprojection_error = math.sqrt(sse / 8.0)
        det.T_best = np.eye(4)
        det.T_best[:3, :3], det.T_best[:3, 3] = rot, t
        jac = _jacobian(rot, t, self._object, k)
        try:
            det.covariance = var * np.linalg.inv(jac.T @ jac)
        except np.linalg.LinAlgError:
            det.covariance = np.diag([1e6] * 6)
        det.flip_angle, det.probability = 0.0, 1.0
        if len(scored) > 1:
            _, _, rot2, t2 = scored[1]
            det.flip_angle = rotation_angle(rot, rot2)
            p_other = 1.0 / (1.0 + math.exp(min(700.0, log_best - scored[1][0])))
            if det.flip_angle > cfg.max_flip_angle:
                det.probability = 1.0 - p_other
            offset = np.concatenate([t2 - t, _rotation_vector(rot2 @ rot.T)])
            det.covariance = det.covariance + p_other * np.outer(offset, offset)
        gate = cfg.max_reprojection_error  # [px]
        if cfg.max_reprojection_ratio > 0.0 and t[2] > 0.0:  # the edge [px] at the tag's depth
            gate = max(gate, cfg.max_reprojection_ratio * k[0, 0] * cfg.marker_size / t[2])
        fit = max(0.0, 1.0 - det.reprojection_error / gate)
        if float(rot[:, 2] @ t) >= 0.0:
            det.reason = "pose facing away from the camera"
        elif det.reprojection_error > gate:
            det.reason = "reprojection error %.2f px > %.2f px" % (det.reprojection_error, gate)
        elif det.probability < cfg.min_probability:
            det.ambiguous = True
            det.reason = ("ambiguous: orientation probability %.3f < %.3f, IPPE solutions "
                          "%.0f deg apart" % (det.probability, cfg.min_probability,
                                              math.degrees(det.flip_angle)))
        else:
            det.confidence = max(1, int(round(100.0 * det.probability * fit)))
