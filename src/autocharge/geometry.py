"""Angles, quaternions and rigid transforms: the one implementation the package uses.

Conventions: quaternions are ``(x, y, z, w)`` as in ``geometry_msgs/Quaternion``; angles in
[rad]; transforms are 4x4 homogeneous matrices ``T_a_b`` that map points of frame ``b`` into
frame ``a`` (so ``T_a_c = T_a_b @ T_b_c``). No ROS imports: the ROS layer converts messages.
"""
import math
from typing import NamedTuple

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Wrap an angle [rad] into [-pi, pi). Never average yaw arithmetically: wrap differences."""
    return (angle + math.pi) % TWO_PI - math.pi


def angle_diff(a, b):
    """Signed smallest difference ``a - b`` [rad], in [-pi, pi)."""
    return wrap_angle(a - b)


def circular_mean(angles, weights=None):
    """Mean direction [rad] of ``angles`` on the circle (NaN for an empty input)."""
    angles = np.asarray(angles, dtype=float)
    if angles.size == 0:
        return float("nan")
    w = np.ones_like(angles) if weights is None else np.asarray(weights, dtype=float)
    return float(math.atan2(np.sum(w * np.sin(angles)), np.sum(w * np.cos(angles))))


def quaternion_from_euler(roll, pitch, yaw):
    """Quaternion ``(x, y, z, w)`` of the fixed-axis roll-pitch-yaw rotation [rad] (REP 103)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def quaternion_from_yaw(yaw):
    """Quaternion ``(x, y, z, w)`` of a rotation by ``yaw`` [rad] about z."""
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def euler_from_quaternion(q):
    """Roll, pitch, yaw [rad] of quaternion ``(x, y, z, w)`` (thesis 4.2.1, eq. of [50]).

    With q0 = w, q1 = x, q2 = y, q3 = z:
    roll = atan2(2(q0 q1 + q2 q3), 1 - 2(q1^2 + q2^2)), pitch = asin(2(q0 q2 - q3 q1)),
    yaw = atan2(2(q0 q3 + q1 q2), 1 - 2(q2^2 + q3^2)). The quaternion is normalised first and
    the asin argument clamped, so rounding never yields NaN.
    """
    x, y, z, w = _unit(q)
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def yaw_from_quaternion(q):
    """Yaw [rad] of quaternion ``(x, y, z, w)``."""
    return euler_from_quaternion(q)[2]


def _unit(q):
    q = np.asarray(q, dtype=float)
    n = float(np.linalg.norm(q))
    if not math.isfinite(n) or n < 1e-12:
        raise ValueError("quaternion %s is not a rotation" % (tuple(q),))
    return q / n


def quaternion_to_matrix(q):
    """3x3 rotation matrix of quaternion ``(x, y, z, w)``."""
    x, y, z, w = _unit(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_to_quaternion(r):
    """Quaternion ``(x, y, z, w)``, w >= 0, of a 3x3 rotation matrix (Shepperd's method)."""
    r = np.asarray(r, dtype=float)
    tr = r[0, 0] + r[1, 1] + r[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4)
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = (s / 4, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s)
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = ((r[0, 1] + r[1, 0]) / s, s / 4, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = ((r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, s / 4, (r[1, 0] - r[0, 1]) / s)
    q = np.asarray(q)
    q = q / np.linalg.norm(q)
    return tuple(float(v) for v in (q if q[3] >= 0 else -q))


def transform(translation, quaternion):
    """4x4 homogeneous transform from a translation [m] and a quaternion ``(x, y, z, w)``."""
    t = np.eye(4)
    t[:3, :3] = quaternion_to_matrix(quaternion)
    t[:3, 3] = np.asarray(translation, dtype=float)
    return t


def transform_parts(t):
    """Translation [m] (3-tuple) and quaternion ``(x, y, z, w)`` of a 4x4 transform."""
    t = np.asarray(t, dtype=float)
    return tuple(float(v) for v in t[:3, 3]), matrix_to_quaternion(t[:3, :3])


def invert(t):
    """Inverse of a rigid 4x4 transform."""
    t = np.asarray(t, dtype=float)
    out = np.eye(4)
    out[:3, :3] = t[:3, :3].T
    out[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return out


def planar_transform(x, y, yaw):
    """4x4 transform of a pose in the floor plane: position [m], heading [rad]."""
    return transform((x, y, 0.0), quaternion_from_yaw(yaw))


class Pose2D(NamedTuple):
    """A pose in the floor plane: position [m] and heading [rad] of a frame in its parent."""
    x: float
    y: float
    yaw: float


def compose(a, b):
    """Pose2D ``a * b``: ``b`` given in frame ``a``, expressed in ``a``'s parent (as
    ``T_p_b = T_p_a @ T_a_b`` for 4x4 transforms)."""
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose2D(a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrap_angle(a.yaw + b.yaw))


def inverse(a):
    """Pose2D of the parent in frame ``a`` (``compose(a, inverse(a))`` is the identity)."""
    c, s = math.cos(a.yaw), math.sin(a.yaw)
    return Pose2D(-c * a.x - s * a.y, s * a.x - c * a.y, wrap_angle(-a.yaw))


def all_finite(*values):
    """True when every value (scalars or arrays) is finite: the guard for NaN/inf input."""
    return all(bool(np.all(np.isfinite(np.asarray(v, dtype=float)))) for v in values)
