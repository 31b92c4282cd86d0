"""The station's pose in the odom frame, filtered over tag measurements and carried by odometry.

Each measurement (distance d [m], angle theta [rad], orientation epsilon [rad], conventions in
``autocharge.docking.measurement``) gives the pose of the station relative to the robot; mapped into
odom with the robot's odometry pose at the measurement's stamp, it is blended into the estimate.
Between measurements the estimate stays fixed in odom, so the robot's pose relative to the
station follows from odometry alone while the tag is out of view (the last centimetres, short
losses, manoeuvres that turn the camera away). In the spirit of opennav_docking's
``PoseFilter(coef, timeout)``.

Station frame (as ``autocharge.sim.judge``): on the floor below the tag centre, x along the
tag's outward normal, y along the tag's x axis, z up. From the definitions of d, theta and
epsilon, the camera sits at ``(d cos theta, d sin theta)`` in it with heading
``pi + epsilon`` (pi = facing the tag squarely); base_link is ``camera_x`` behind the camera.

Blending with weight ``coef`` of the new measurement: position ``p = (1 - coef) p + coef p_m``;
heading on the circle ``yaw = wrap(yaw + coef wrap(yaw_m - yaw))``, which is the slerp of the
two rotations about z (never an arithmetic mean of yaw angles). A measurement more than
``timeout`` after the previous one restarts the estimate instead of blending with a stale one.
"""
import math
from dataclasses import dataclass
from typing import Optional

from autocharge.config import check
from autocharge.geometry import Pose2D, all_finite, compose, inverse, wrap_angle


def camera_in_station(distance_angle):
    """Pose2D of camera_link in the station frame for a DistanceAngle (d [m], theta, epsilon [rad])."""
    d, theta, epsilon = distance_angle
    return Pose2D(d * math.cos(theta), d * math.sin(theta), wrap_angle(math.pi + epsilon))


def base_in_station(distance_angle, camera_x):
    """Pose2D of base_link in the station frame; the camera is ``camera_x`` [m] ahead of it."""
    return compose(camera_in_station(distance_angle), Pose2D(-camera_x, 0.0, 0.0))


def station_in_odom(distance_angle, odom_pose, camera_x):
    """Pose2D of the station in odom, from a measurement and base_link's odom pose (Pose2D)
    at the measurement's stamp."""
    return compose(odom_pose, inverse(base_in_station(distance_angle, camera_x)))


@dataclass
class PoseFilterConfig:
    coef: float = 0.3     # [-] weight of a new measurement, (0, 1]; 1 = no filtering
    timeout: float = 2.0  # [s] gap between measurements after which the estimate restarts

    def __post_init__(self):
        self.coef = check("coef", self.coef, 0.0, 1.0, low_open=True)
        self.timeout = check("timeout", self.timeout, 0.0, low_open=True)


class StationPoseFilter:
    """``update(stamp, distance_angle, odom_pose)`` per tag measurement; ``pose`` is the
    estimate (Pose2D of the station in odom, None before the first measurement)."""

    def __init__(self, config, camera_x):
        self.config = config or PoseFilterConfig()
        self.camera_x = check("camera_x", camera_x)  # [m] camera_link ahead of base_link
        self.reset()

    def reset(self):
        self.pose: Optional[Pose2D] = None
        self.stamp = None   # [s] stamp of the last measurement blended in
        self.count = 0      # [-] measurements blended in since the last restart

    def update(self, stamp, distance_angle, odom_pose):
        """Blend one measurement in; return the estimate. A non-finite measurement or one older
        than the last raises ValueError and leaves the estimate as it was."""
        if not all_finite(stamp, tuple(distance_angle), tuple(odom_pose)) or distance_angle[0] < 0:
            raise ValueError("station pose filter: bad measurement %r at %r (odom %r)"
                             % (distance_angle, stamp, odom_pose))
        if self.stamp is not None and stamp < self.stamp:
            raise ValueError("station pose filter: measurement at %.3f s older than the last "
                             "(%.3f s)" % (stamp, self.stamp))
        m = station_in_odom(distance_angle, odom_pose, self.camera_x)
        if self.pose is None or stamp - self.stamp > self.config.timeout:
            self.pose, self.count = m, 0
        else:
            k = self.config.coef
            self.pose = Pose2D((1 - k) * self.pose.x + k * m.x, (1 - k) * self.pose.y + k * m.y,
                               wrap_angle(self.pose.yaw + k * wrap_angle(m.yaw - self.pose.yaw)))
        self.stamp = stamp
        self.count += 1
        return self.pose

    def age(self, t):
        """[s] since the last measurement (inf before the first)."""
        return math.inf if self.stamp is None else t - self.stamp

    def robot_in_station(self, odom_pose):
        """Pose2D of base_link in the station frame from its odom pose (None without estimate)."""
        return None if self.pose is None else compose(inverse(self.pose), odom_pose)
