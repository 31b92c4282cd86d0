"""A fast kinematic closed loop for docking controllers (numpy only, no pybullet, no ROS).

World = the ``station`` frame (floor below the tag centre, x along the tag's outward normal).
The robot is a unicycle whose wheel rim speeds follow the command within an acceleration limit
(as the pybullet bridge's ``wheel_acceleration``); the camera sits ``camera_x`` ahead of
base_link at the tag centre's height. The tag picture (black square plus white margin) is seen
only when all four of its corners project into the pinhole image with ``image_margin`` pixels
to spare, the camera is in front of the tag, within ``max_range`` and at most
``max_view_angle`` off its normal. Each camera frame then yields a DistanceAngle with gaussian
noise, delivered ``latency`` later together with the odometry pose at the frame's stamp.
Odometry is the true pose expressed in an odom frame that starts at the robot's start pose
(as the bridge's encoder odometry), optionally with a heading drift per metre driven.

``reality`` (an ``autocharge.sim.reality.Reality``, None: the ideal world) moves the true camera
by its mount error in the floor plane (``mount_x``, ``mount_y``, ``mount_yaw``, in the camera's
own axes) and the tag on the station against the pad (``tag_y``, ``tag_yaw``), and its printed
size (``tag_scale``: the distance measured is the true one / (1 + tag_scale), as a lens or focal
length the camera_info lacks misjudges it); the robot still believes the URDF's mount and the
database's tag. A frame is then measured as the pipeline
does (``autocharge.docking.measurement``): distance and bearing of the tag centre from the true
camera, the orientation epsilon from odometry (the robot's heading against facing the station;
``orientation_source`` "odom", the node's default) or from the tag's normal ("tag"), and theta =
epsilon + bearing. ``pad_charger()`` is the simulation's charger (``autocharge.sim.charger``'s
tolerances) on the true receiver.
"""
import math
from dataclasses import dataclass
from typing import List, NamedTuple, Optional

import numpy as np

from autocharge.config import check
from autocharge.docking.dock import ChargingSignal
from autocharge.docking.measurement import DistanceAngle
from autocharge.geometry import Pose2D, compose, inverse, wrap_angle
from autocharge.kinematics import arc_step, body_twist, wheel_speeds
from autocharge.docking.station_filter import base_in_station
from autocharge.robot_model import from_urdf, package_robot
from autocharge.sim.charger import ChargingConfig
from autocharge.sim.reality import Reality
from autocharge.docking.types import FINAL_STATES, TagMeasurement

# corners of the robot's footprint in base_link [m]: chassis and wheel tyres of urdf/robot.urdf
FOOTPRINT = package_robot().footprint()


@dataclass
class KinematicConfig:
    dt: float = 0.01                   # [s] integration step
    control_period: float = 0.1        # [s] one controller update (10 Hz)
    camera_period: float = 0.1         # [s] one camera frame (10 Hz)
    latency: float = 0.1               # [s] camera frame stamp to its measurement at the controller
    camera_x: float = from_urdf("camera_x")  # [m] camera_link ahead of base_link (urdf/robot.urdf)
    horizontal_fov: float = 1.0472     # [rad] 60 deg
    image_width: int = 640             # [px]
    image_height: int = 480            # [px]
    image_margin: float = 5.0          # [px] the picture's corners stay this far inside the image
    picture_size: float = 0.1875       # [m] tag picture edge: 0.15 black square + white margin
    max_range: float = 5.0             # [m] detection range
    max_view_angle: float = 1.22       # [rad] largest angle between tag normal and line of sight
    wheel_separation: float = from_urdf("wheel_separation")  # [m] (urdf/robot.urdf)
    wheel_acceleration: float = 1.0    # [m/s^2] limit on each wheel's rim-speed change
    wheel_speed_max: float = 0.3       # [m/s] rim-speed saturation
    distance_noise: float = 0.01       # [-] sigma of d relative to d
    angle_noise: float = 0.002         # [rad] sigma of theta
    orientation_noise: float = 0.003   # [rad] sigma of epsilon
    odom_drift: float = 0.0            # [rad/m] heading error of odometry per metre driven
    covered_after: float = math.inf    # [s] from this time on the tag is covered (never seen)
    reality: Optional[Reality] = None  # the world's mount and tag errors (None: ideal)
    orientation_source: str = "odom"   # epsilon from odometry ("odom") or the tag's normal ("tag")

    def __post_init__(self):
        for name in ("dt", "control_period", "camera_period", "horizontal_fov", "picture_size",
                     "max_range", "wheel_separation", "wheel_speed_max"):
            setattr(self, name, check(name, getattr(self, name), 0.0, low_open=True))
        for name in ("latency", "camera_x", "image_margin", "max_view_angle", "wheel_acceleration",
                     "distance_noise", "angle_noise", "orientation_noise"):
            setattr(self, name, check(name, getattr(self, name), 0.0))
        self.odom_drift = check("odom_drift", self.odom_drift)
        if self.orientation_source not in ("odom", "tag"):
            raise ValueError("orientation_source=%r must be odom or tag" % (self.orientation_source,))
        self.covered_after = float(self.covered_after)


class KinematicWorld:
    """Robot, camera and tag; ``step(v, w, duration)`` drives, ``frame()`` takes a picture."""

    def __init__(self, config, start, rng):
        self.cfg = config
        self.pose = Pose2D(*start)        # base_link in the station frame (truth)
        self.odom = Pose2D(0.0, 0.0, 0.0) # base_link in odom: integrated, starts at the start pose
        self.rim = [0.0, 0.0]             # [m/s] left, right rim speeds
        self.time = 0.0                   # [s]
        self.rng = rng
        self.min_clearance = math.inf     # [m] smallest footprint x (tag plane at x = 0)
        self.update_clearance()

    def camera(self):
        """The camera where the robot believes it (the URDF's mount), station frame."""
        return compose(self.pose, Pose2D(self.cfg.camera_x, 0.0, 0.0))

    def seen_camera(self):
        """The true camera in the true tag's frame (x out of its face): what the image shows.
        The ideal world's is camera() itself."""
        r = self.cfg.reality
        cam = self.camera()
        if r is None or r.is_ideal():
            return cam
        cam = compose(cam, Pose2D(r.mount_x, r.mount_y, r.mount_yaw))
        return compose(inverse(Pose2D(0.0, r.tag_y, r.tag_yaw)), cam)

    def step(self, v, w, duration):
        c = self.cfg
        wl, wr = wheel_speeds(v, w, c.wheel_separation, 1.0)  # radius 1: rim speeds [m/s]
        for _ in range(int(round(duration / c.dt))):
            for i, target in enumerate((wl, wr)):
                target = min(max(target, -c.wheel_speed_max), c.wheel_speed_max)
                a = c.wheel_acceleration * c.dt
                self.rim[i] += min(max(target - self.rim[i], -a), a)
            vb, wb = body_twist(self.rim[0], self.rim[1], c.wheel_separation, 1.0)
            self.pose = arc_step(self.pose, vb * c.dt, wb * c.dt)
            # odometry: the same motion, its heading rate off by odom_drift per metre
            self.odom = arc_step(self.odom, vb * c.dt, (wb + c.odom_drift * abs(vb)) * c.dt)
            self.time += c.dt
            self.update_clearance()

    def update_clearance(self):
        for fx, fy in FOOTPRINT:
            self.min_clearance = min(self.min_clearance, compose(self.pose, Pose2D(fx, fy, 0.0)).x)

    def tag_visible(self):
        c = self.cfg
        cam = self.seen_camera()
        if self.time >= c.covered_after:
            return False
        if cam.x <= 0.0 or math.hypot(cam.x, cam.y) > c.max_range:
            return False
        if abs(math.atan2(cam.y, cam.x)) > c.max_view_angle:
            return False
        f = (c.image_width / 2.0) / math.tan(c.horizontal_fov / 2.0)
        h = c.picture_size / 2.0
        cs, sn = math.cos(cam.yaw), math.sin(cam.yaw)
        for py in (-h, h):
            dx, dy = -cam.x, py - cam.y
            forward, left = dx * cs + dy * sn, -dx * sn + dy * cs
            if forward <= 0.0:
                return False
            if abs(f * left / forward) > c.image_width / 2.0 - c.image_margin:
                return False
            if f * h / forward > c.image_height / 2.0 - c.image_margin:  # top and bottom corners
                return False
        return True

    def frame(self):
        """DistanceAngle with noise of the current camera pose, or None when the tag is not seen."""
        if not self.tag_visible():
            return None
        c = self.cfg
        cam = self.camera()
        d = math.hypot(cam.x, cam.y)
        noise = self.rng.standard_normal(3)
        if c.reality is not None and not c.reality.is_ideal():
            return self._measured(noise)
        return DistanceAngle(d * (1.0 + c.distance_noise * noise[0]),
                             math.atan2(cam.y, cam.x) + c.angle_noise * noise[1],
                             wrap_angle(cam.yaw - math.pi + c.orientation_noise * noise[2]))


    def _measured(self, noise):
        """DistanceAngle as the pipeline measures it through the world's errors (module doc)."""
        c = self.cfg
        seen = self.seen_camera()
        bearing = wrap_angle(math.atan2(-seen.y, -seen.x) - seen.yaw)  # tag centre in the image
        facing = seen.yaw if c.orientation_source == "tag" else self.camera().yaw
        epsilon = wrap_angle(facing - math.pi + c.orientation_noise * noise[2])
        d = math.hypot(seen.x, seen.y) / (1.0 + c.reality.tag_scale)  # a bigger tag looks nearer
        return DistanceAngle(d * (1.0 + c.distance_noise * noise[0]),
                             wrap_angle(epsilon + bearing + c.angle_noise * noise[1]), epsilon)


def pad_charger(config=None, receiver_x=None):
    """The simulation's charger as a function of the true camera errors (lateral [m], heading
    [rad], distance [m]) for run_docking's ``charging_at``: the receiver (``receiver_x`` [m]
    behind the camera, None: urdf/robot.urdf's) within ``tolerance`` of the pad centre (where
    it is with the camera at the docking point) and the heading within heading_tolerance
    (``autocharge.sim.charger.ChargingConfig``; the robot stands still at a final state)."""
    cfg = config or ChargingConfig()
    rx = package_robot().receiver_behind_camera if receiver_x is None else receiver_x

    def charging(lateral, heading, distance):
        # the receiver rx behind the camera, whose heading is pi + heading
        along = distance + rx * math.cos(heading) - rx
        across = lateral + rx * math.sin(heading)
        return math.hypot(along, across) <= cfg.tolerance and abs(heading) <= cfg.heading_tolerance
    return charging


class Run(NamedTuple):
    state: str              # the controller's state at the end
    error_code: str         # its error's code, "" without
    lateral_error: float    # [m] true camera offset from the line, station y
    heading_error: float    # [rad] true heading error
    distance_error: float   # [m] true camera x - distance_min
    time: float             # [s]
    retries: int            # [-]
    min_clearance: float    # [m] smallest footprint x seen (< 0: crossed the tag plane)
    speed: float            # [m/s] largest wheel rim speed at the end (0: stopped)
    frames_seen: int        # [-]
    frames_missed: int      # [-] camera frames without the tag while driving forwards (towards
                            #     the station, where the tag should stay in view)
    states: List[str]       # the sequence of states the controller went through


def run_docking(controller, start, config=None, seed=0, time_limit=120.0, settle=1.0,
                charging_at=None):
    """Dock ``controller`` (a SmoothDockingController or the thesis's adapter
    autocharge.docking.thesis.ThesisDocking: ``reset()``, ``update(t, measurement, odom_pose)
    -> Command``, one update per control period, its goal's dock ``controller.dock``) from
    base_link pose ``start`` (station frame); return a Run with the true errors against the
    dock's docking point ``settle`` [s] after the controller reached a final state, or at
    ``time_limit`` [s]. ``charging_at``: None = no charging signal; else a function of the true
    camera errors (lateral [m], heading [rad], distance [m]) saying whether the charger charges,
    given each cycle to the dock's charging signal (as the battery state is in ROS)."""
    cfg = config or KinematicConfig()
    world = KinematicWorld(cfg, start, np.random.default_rng(seed))
    distance_min = controller.dock.docking_distance
    signal = controller.dock.charging = None if charging_at is None else ChargingSignal()
    controller.reset()
    pending = []            # (delivery time, TagMeasurement)
    next_frame = 0.0
    states, seen, missed, end_time = [], 0, 0, None
    cmd = None
    while world.time < time_limit:
        t = world.time
        while next_frame <= t + 1e-9:
            da = world.frame()
            if da is not None:
                pending.append((next_frame + cfg.latency,
                                TagMeasurement(next_frame, da, world.odom)))
                seen += 1
            elif cmd is not None and cmd.linear > 0.0:
                missed += 1
            next_frame += cfg.camera_period
        ready = [m for (when, m) in pending if when <= t + 1e-9]
        pending = [(when, m) for (when, m) in pending if when > t + 1e-9]
        if signal is not None:
            signal.update(t, bool(charging_at(*_true_errors(world, distance_min))))
        # camera and control at the same rate: at most one measurement is ready per cycle
        cmd = controller.update(t, ready[-1] if ready else None, world.odom)
        if not states or states[-1] != cmd.state:
            states.append(cmd.state)
        if cmd.state in FINAL_STATES and end_time is None:
            end_time = t
        if end_time is not None and t - end_time >= settle:
            break
        world.step(cmd.linear, cmd.angular, cfg.control_period)
    lateral, heading, distance = _true_errors(world, distance_min)
    return Run(cmd.state, cmd.error.code if cmd.error else "", lateral, heading, distance,
               end_time if end_time is not None else world.time, cmd.retries, world.min_clearance,
               max(abs(r) for r in world.rim), seen, missed, states)


def _true_errors(world, distance_min):
    """(lateral [m], heading [rad], distance [m]) of the true camera, as autocharge.sim.judge."""
    cam = world.camera()
    return cam.y, wrap_angle(cam.yaw - math.pi), cam.x - distance_min


def start_pose(distance, theta, bearing, camera_x=None):
    """base_link pose (station frame) for a camera ``distance`` [m] from the tag at ``theta``
    [rad] off its perpendicular line, the tag at ``bearing`` [rad] in the image (epsilon =
    theta - bearing, as ``autocharge.bench.envelope``); ``camera_x`` [m] None: urdf/robot.urdf's."""
    if camera_x is None:
        camera_x = package_robot().camera_x
    return base_in_station(DistanceAngle(distance, theta, theta - bearing), camera_x)


def sample_starts(n, seed, distance=(0.6, 3.5), theta_max=math.radians(25),
                  bearing_max=math.radians(20), camera_x=None):
    """``n`` start poses drawn uniformly: distance [m] in the range, |theta| <= theta_max,
    |bearing| <= bearing_max [rad] (the issue's envelope: tag in view with a 10 deg margin)."""
    rng = np.random.default_rng(seed)
    return [start_pose(rng.uniform(*distance), rng.uniform(-theta_max, theta_max),
                       rng.uniform(-bearing_max, bearing_max), camera_x) for _ in range(n)]
