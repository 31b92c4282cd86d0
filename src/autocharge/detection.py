"""AR tag detection and pose (the part of ar_track_alvar's ``individualMarkersNoKinect`` the
docking needs, thesis 4.2.1): find the station's square marker in a camera image and give its
pose in the camera's optical frame.

Detection is cv2.aruco (any predefined dictionary, AprilTag 36h11 by default) with sub-pixel
corner refinement; the pose is solvePnP's IPPE_SQUARE (general IPPE where that returns NaN),
which has two solutions for a square: the tag turned one way or the mirror way. Picking the
wrong one flips the tag's yaw, which would steer the docking the wrong way, so a pose is only
given out when the two solutions agree (within ``max_flip_angle``), or the better one fits
clearly better (``max_ambiguity``) on a tag large enough in the image to tell (``min_side``).
``Detection.reason`` says why a pose was withheld. The position of a withheld ambiguous pose
is still good (both solutions share it): ``Detection.T_best``.

Tag frame (ar_track_alvar's): origin at the tag centre, x right, y up, z out of the tag face
towards the camera. Optical frame: z forward, x right, y down.
"""
import dataclasses
import math
from typing import Optional

import cv2
import numpy as np

from autocharge import geometry, tag_image
from autocharge.config import ConfigError, check


class DetectionInputError(ValueError):
    """The image or the camera model cannot be used (wrong shape or type, NaN, bad K)."""


@dataclasses.dataclass
class DetectorConfig:
    """Parameters of TagDetector (units in the comments)."""
    marker_size: float = tag_image.DEFAULT_SIZE   # [m] edge of the tag's black square
    dictionary: str = tag_image.DEFAULT_DICTIONARY  # cv2.aruco dictionary name
    max_reprojection_error: float = 1.5   # [px] RMS corner reprojection error above which no pose
    max_ambiguity: float = 0.4            # [-] ambiguity (see Detection) above which two
    #                                       differing IPPE solutions count as indistinguishable
    corner_noise: float = 0.1             # [px] corner error floor added to both IPPE errors
    #                                       before their ratio: below it a ratio is only noise
    max_flip_angle: float = 0.15          # [rad] rotation between the two IPPE solutions up to
    #                                       which they count as the same pose (no ambiguity)
    min_side: float = 20.0                # [px] shortest tag side below which two differing
    #                                       solutions are never told apart
    max_border_error_rate: float = 0.35   # [-] fraction of wrong border cells cv2.aruco accepts

    def __post_init__(self):
        self.marker_size = check("marker_size", self.marker_size, 0.0, 10.0, low_open=True)
        try:
            tag_image.dictionary(self.dictionary)
        except (ValueError, TypeError, AttributeError) as e:
            raise ConfigError("parameter dictionary: %s" % (e,))
        self.max_reprojection_error = check("max_reprojection_error",
                                            self.max_reprojection_error, 0.0, low_open=True)
        self.max_ambiguity = check("max_ambiguity", self.max_ambiguity, 0.0, 1.0)
        self.corner_noise = check("corner_noise", self.corner_noise, 0.0)
        self.max_flip_angle = check("max_flip_angle", self.max_flip_angle, 0.0, math.pi)
        self.min_side = check("min_side", self.min_side, 0.0)
        self.max_border_error_rate = check("max_border_error_rate",
                                           self.max_border_error_rate, 0.0, 1.0)


@dataclasses.dataclass
class Detection:
    """One decoded tag. Use ``T_optical_tag`` (None unless ``ok``); ``T_best`` is there for a
    consumer that needs only the position: when ``ambiguous`` its rotation may be mirrored."""
    id: int
    corners: np.ndarray                   # [px] 4x2, TL, TR, BR, BL of the black square
    side: float                           # [px] shortest side of the quadrilateral
    T_best: Optional[np.ndarray]          # 4x4 tag -> optical frame [m], the better IPPE
    #                                       solution; None when no finite pose in front
    reprojection_error: float             # [px] RMS, of T_best
    ambiguity: float                      # [-] (e_best + noise) / (e_other + noise), 0..1
    flip_angle: float                     # [rad] rotation between the two IPPE solutions
    confidence: int                       # [%] 0..100, see TagDetector.pose_from_corners
    ambiguous: bool = False               # the two solutions differ and cannot be told apart
    reason: str = ""                      # why the pose is not ok; "" when it is

    @property
    def ok(self):
        """True when the pose passed every gate and may be used."""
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


class TagDetector:
    """Finds tags of one dictionary and estimates their pose (see the module docstring)."""

    def __init__(self, config=None):
        self.config = config if config is not None else DetectorConfig()
        params = cv2.aruco.DetectorParameters()
        # sub-pixel corners: without them depth is biased long on hard-edged (rendered) images
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        params.maxErroneousBitsInBorderRate = self.config.max_border_error_rate
        self._aruco = cv2.aruco.ArucoDetector(tag_image.dictionary(self.config.dictionary), params)
        self._object = tag_image.tag_corners(self.config.marker_size).astype(np.float64)

    def detect(self, image, K, D=None, color="rgb"):
        """Tags in ``image`` (gray, RGB(A), or BGR(A) with color="bgr") seen by a camera of
        intrinsics ``K`` (3x3 [px]) and distortion ``D`` (OpenCV order, None for none).

        Returns a list of Detection, one per decoded tag, sorted by id; only those with
        ``ok`` have ``T_optical_tag``. Raises DetectionInputError for an unusable image or K.
        """
        gray = to_gray(image, color)
        k, d = camera_model(K, D)
        corners, ids, _ = self._aruco.detectMarkers(gray)
        if ids is None:
            return []
        out = [self.pose_from_corners(int(i), c.reshape(4, 2), k, d)
               for i, c in zip(ids.ravel(), corners)]
        return sorted(out, key=lambda det: det.id)

    def pose_from_corners(self, marker_id, corners, K, D=None):
        """Detection of tag ``marker_id`` from its 4 image corners [px] (TL, TR, BR, BL, as
        cv2.aruco gives them), with every gate of ``detect``."""
        cfg = self.config
        k, d = camera_model(K, D)
        corners = np.asarray(corners, dtype=np.float64).reshape(4, 2)
        sides = np.linalg.norm(corners - np.roll(corners, -1, axis=0), axis=1)
        side = float(sides.min())
        det = Detection(marker_id, corners, side, None, float("nan"), float("nan"),
                        float("nan"), 0)
        if not geometry.all_finite(corners):
            det.reason = "corners not finite"
            return det
        # IPPE_SQUARE can report success with NaN for a square seen exactly head-on and centred
        # on the principal point (it happens in simulation); general IPPE then still solves it
        sols = []
        for method in (cv2.SOLVEPNP_IPPE_SQUARE, cv2.SOLVEPNP_IPPE):
            try:
                _, rvecs, tvecs, errors = cv2.solvePnPGeneric(self._object, corners, k, d,
                                                              flags=method)
            except cv2.error as e:
                det.reason = "solvePnP failed: %s" % (str(e).strip().splitlines()[-1],)
                return det
            sols = [(float(e), cv2.Rodrigues(r)[0], t.ravel())
                    for r, t, e in zip(rvecs, tvecs, np.ravel(errors))
                    if geometry.all_finite(r, t, e)]
            if sols:
                break
        if not sols:
            det.reason = "no finite pose"
            return det
        sols.sort(key=lambda s: s[0])
        err, rot, t = sols[0]
        det.reprojection_error = err
        det.flip_angle, det.ambiguity = 0.0, 0.0
        if len(sols) > 1:
            det.flip_angle = rotation_angle(rot, sols[1][1])
            # PhotonVision's ratio, with a noise floor: two sub-noise errors say nothing
            other = sols[1][0] + cfg.corner_noise
            det.ambiguity = (err + cfg.corner_noise) / other if other > 0 else 1.0
        # confidence: the fit (1 at zero error, 0 at the gate), times how clearly the better
        # solution wins when the two differ
        fit = max(0.0, 1.0 - err / cfg.max_reprojection_error)
        clear = 1.0 - det.ambiguity if det.flip_angle > cfg.max_flip_angle else 1.0
        det.confidence = int(round(100.0 * fit * clear))
        if t[2] <= 0.0 or float(rot[:, 2] @ t) >= 0.0:
            det.reason = "pose behind the camera or facing away"
            return det
        det.T_best = np.eye(4)
        det.T_best[:3, :3], det.T_best[:3, 3] = rot, t
        differ = det.flip_angle > cfg.max_flip_angle
        if err > cfg.max_reprojection_error:
            det.reason = "reprojection error %.2f px > %.2f px" % (err, cfg.max_reprojection_error)
        elif differ and side < cfg.min_side:
            det.ambiguous = True
            det.reason = ("ambiguous: tag %.0f px < %.0f px, IPPE solutions %.0f deg apart"
                          % (side, cfg.min_side, math.degrees(det.flip_angle)))
        elif differ and det.ambiguity > cfg.max_ambiguity:
            det.ambiguous = True
            det.reason = ("ambiguous: IPPE error ratio %.2f > %.2f, solutions %.0f deg apart"
                          % (det.ambiguity, cfg.max_ambiguity, math.degrees(det.flip_angle)))
        return det
