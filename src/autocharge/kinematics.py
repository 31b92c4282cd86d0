"""Differential-drive kinematics (thesis 5.1, figure 5.1), shared by the simulation, the
odometry and the wheel-speed controller.

v     [m/s]   linear speed of base_link along its x axis
w     [rad/s] angular speed about z (counterclockwise positive, REP 103)
wl/wr [rad/s] left/right wheel angular speeds (positive drives the robot forward)
separation [m] distance between the two wheel contact points; radius [m] wheel radius.
"""
import math

from autocharge.geometry import Pose2D, wrap_angle


def wheel_speeds(v, w, separation, radius):
    """Inverse kinematics: (wl, wr) [rad/s] for a body twist (v [m/s], w [rad/s])."""
    half = 0.5 * separation * w
    return (v - half) / radius, (v + half) / radius


def body_twist(wl, wr, separation, radius):
    """Forward kinematics: (v [m/s], w [rad/s]) from wheel speeds (wl, wr) [rad/s].

    v = r (wr + wl) / 2 and w = r (wr - wl) / separation: the difference of the wheel speeds
    (the thesis's 5.4.2 ``(V_right + V_left)/d`` is a typo for it).
    """
    return radius * (wr + wl) / 2.0, radius * (wr - wl) / separation


def arc_step(pose, ds, dth):
    """Pose2D after moving ``ds`` [m] along an arc that turns ``dth`` [rad] from ``pose``: the
    chord of the arc, of length ds sinc(dth / 2), in the direction yaw + dth / 2 (exact for a
    constant curvature, the midpoint rule for a straight step)."""
    half = 0.5 * dth
    chord = ds * (1.0 - half * half / 6.0 if abs(half) < 1e-4 else math.sin(half) / half)
    phi = pose.yaw + half
    return Pose2D(pose.x + chord * math.cos(phi), pose.y + chord * math.sin(phi),
                  wrap_angle(pose.yaw + dth))
