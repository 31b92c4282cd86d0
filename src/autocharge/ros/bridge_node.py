"""pybullet bridge node: the simulated robot, station and camera on ROS topics, in place of
Gazebo with gazebo_ros_diff_drive and gazebo_ros_camera (thesis 4.1.2, 4.1.3).

It owns sim time: it steps autocharge.sim.world.World at ``~physics_rate`` and publishes
``/clock``, so every node runs on sim time (the launch sets /use_sim_time). With ``~lockstep``
sim time stops after each camera frame until the pipeline answers with a ``cmd_vel`` (or
``~lockstep_timeout`` of wall clock passes), so results do not depend on the machine's load;
frames nobody subscribes to are not waited for.

Subscribes  cmd_vel (geometry_msgs/Twist): linear.x [m/s], angular.z [rad/s]
Publishes   /clock (rosgraph_msgs/Clock) at ~update_rate and at every camera frame
            odom (nav_msgs/Odometry) ~odometry_frame -> ~robot_base_frame (REP 120's
            base_footprint, the URDF's root), twist in the child
            tf ~odometry_frame -> ~robot_base_frame; tf_static world -> station, world -> odom
            joint_states (sensor_msgs/JointState) wheel angles [rad] and speeds [rad/s]
            ground_truth/odom (nav_msgs/Odometry) world -> base_link
            ground_truth/contact (std_msgs/Bool, latched, on change) true while the robot
            touches station or wall
            battery_state (sensor_msgs/BatteryState) at ~battery_rate: CHARGING while the
            robot's receiver is on a dock's pad (autocharge.sim.charger, from ground truth)
            ground_truth/charging (std_msgs/Bool) the same, for evaluation
            camera/image_raw (sensor_msgs/Image, rgb8), camera/camera_info (sensor_msgs/CameraInfo)
The state topics go out at ``~update_rate`` and at the stamp of every camera frame, before it;
odom, joint_states and ground_truth/odom only while something subscribes to them. A frame is
drawn before the wait for the answer to the last one (that answer acts from the frame's time on),
so the render and the pipeline share the two cores. In lockstep the state of the times between
a frame and its answer is held back until the answer is in: nothing stamped after a frame
reaches the pipeline before it has answered the frame, so its inputs do not depend on load.

``~drive: firmware`` (autocharge.sim.firmware_drive): the wheels are driven by the motor model
from the real firmware under simavr, in lockstep; its serial line is a pty under
``~serial_link`` for the host's serial_bridge; the odometry node publishes odom from the
firmware's ticks (``~odometry_source: external``: no odom here), the firmware's battery
voltage gives battery_state (battery_monitor), and /clock also goes out before every byte the
firmware sends (the host stamps the firmware's messages with it).

Services (Gazebo's reset_world and set_model_state, for soaks and tests that run many dockings
in one launch): ``~reset`` (std_srvs/Trigger) puts the robot back in its start state (the start
pose, at rest, wheel angles and encoder odometry zero, the battery at ``~battery_initial``);
``~teleport`` (autocharge/Teleport: x [m], y [m], yaw [rad] of base_link in world) puts it at
a pose, at rest. Both drop the last cmd_vel and stop the wheels, and happen in the main loop
between two physics steps (the call returns once done); sim time goes on. With
``odometry_source: world`` odom jumps with the robot, with ``encoder`` or ``external`` it does
not (a robot carried elsewhere) until a reset zeroes the encoder odometry.
"""
import collections
import dataclasses
import threading
import time

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import TransformStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import BatteryState, CameraInfo, Image, JointState
from std_msgs.msg import Bool
from std_srvs.srv import Trigger, TriggerResponse
from tf2_msgs.msg import TFMessage

from autocharge import geometry, kinematics
from autocharge.sim import charger
from autocharge.config import ConfigError, check
from autocharge.ros import params
from autocharge.ros.conversions import (matrix_to_pose, matrix_to_transform, numpy_to_image,
                                        sec_to_stamp)
from autocharge.ros.publishers import sync_publisher
from autocharge.ros.wall_timeouts import WallTimeouts
from autocharge.sim.firmware_drive import COMMAND_TOPIC, DriveChainConfig, FirmwareDrive
from autocharge.sim.pacing import Pacer
from autocharge.sim.stagetimer import StageTimer
from autocharge.sim.world import World, WorldConfig
from autocharge.srv import Teleport, TeleportResponse

# Odometry covariance, as gazebo_ros_diff_drive fills it: (x, y, z, roll, pitch, yaw) diagonal
# [m^2, rad^2]; z, roll and pitch are not observed by a planar robot (huge variance).
ODOM_COVARIANCE_DIAGONAL = (1e-5, 1e-5, 1e12, 1e12, 1e12, 1e-3)
GEOMETRY_MISMATCH = 0.001  # [m] wheel parameters further than this from the URDF are warned of
LOCKSTEP_START = 1.0       # [s] sim time a lockstep run starts at, whatever the start-up took
#                            (its start frame is stamped one camera period before)
FIRMWARE_BOOT = 0.2        # [s] firmware time run before the host is waited for (its setup())
FIRMWARE_PHASE = 0.05      # [s] the run starts this long after a wheel_encoder message of the
#                            firmware: the same phase of its 100 ms period in every run
CLOCK_LEAD = 0.005         # [s] wall clock the /clock goes out before the firmware's bytes
PREROLL_REPLY_TIMEOUT = 0.2  # [s] wall clock: wait for the host while the chain comes up
MOVE_TIMEOUT = 10.0        # [s] wall clock a ~reset / ~teleport call waits for the main loop
LATENCY_WINDOW = 2000      # [frames] pipeline latencies and stage times kept for the summary
#                            (the last ones; more than a docking's 120 s time limit at 10 Hz)
DRIVES = ("ideal", "firmware")
ODOMETRY_SOURCES = ("world", "encoder", "external")


@dataclasses.dataclass
class BridgeConfig(WorldConfig):
    """World parameters plus the ROS side: rates, frames, pacing and lockstep."""
    update_rate: float = 20.0           # [Hz] odom, tf, joint_states, ground truth
    camera_rate: float = 10.0           # [Hz] camera frames (sim time)
    odometry_source: str = "world"      # "world" (true pose), "encoder" (wheel integration) or
    #                                     "external" (none here: an odometry node publishes it)
    drive: str = "ideal"                # "ideal" (velocity-controlled wheels) or "firmware"
    firmware_elf: str = ""              # drive firmware: the firmware ELF (firmware/build/)
    firmware_harness: str = ""          # drive firmware: firmware/sim/build/base_cosim
    serial_link: str = ""               # drive firmware: symlink to the firmware's pty (the
    #                                     host serial_bridge's port)
    odometry_frame: str = "odom"
    robot_base_frame: str = "base_footprint"  # child of odom: a frame of the robot URDF
    world_frame: str = "world"
    camera_frame: str = "camera_link_optical"  # frame_id of the images
    battery_rate: float = 2.0           # [Hz] battery_state and ground_truth/charging (sim time)
    charge_tolerance: float = 0.02      # [m] receiver to pad centre, radial, for charging
    charge_heading_tolerance: float = 0.0872664626  # [rad] from facing the tag (5 deg)
    charge_stop_speed: float = 0.005    # [m/s] the receiver slower than this stands still
    charge_stop_turn_rate: float = 0.02  # [rad/s] and turning slower than this
    battery_initial: float = 0.5        # [-] state of charge at the start
    battery_charge_rate: float = 0.005  # [1/s] state of charge gained per second on a pad
    battery_discharge_rate: float = 0.0002  # [1/s] lost per second off the pads
    battery_voltage_empty: float = 6.6  # [V] at 0 %
    battery_voltage_full: float = 8.4   # [V] at 100 %
    battery_charge_voltage_rise: float = 0.2  # [V] the charger lifts the voltage by this
    pace: float = 1.0                   # [-] target real-time factor, 0 = as fast as possible
    lockstep: bool = False              # wait for a cmd_vel after each camera frame
    lockstep_timeout: float = 1.0       # [s] wall clock: give up waiting and go on
    lockstep_latency: int = 1           # [frames] the answer to a frame acts this many frames
    #                                     later: 0 = at once (the world waits), 1 = at the next
    #                                     frame (the world runs on meanwhile: a camera
    #                                     pipeline's latency, and both cores busy)
    startup_timeout: float = 120.0      # [s] wall clock: lockstep holds t = 0 until answered

    def __post_init__(self):
        super().__post_init__()
        self.update_rate = check("update_rate", self.update_rate, 0.0, self.physics_rate,
                                 low_open=True)
        self.camera_rate = check("camera_rate", self.camera_rate, 0.0, self.physics_rate,
                                 low_open=True)
        if self.odometry_source not in ODOMETRY_SOURCES:
            raise ConfigError("parameter odometry_source=%r must be one of %s"
                              % (self.odometry_source, ", ".join(ODOMETRY_SOURCES)))
        if self.drive not in DRIVES:
            raise ConfigError("parameter drive=%r must be one of %s" % (self.drive, ", ".join(DRIVES)))
        if self.drive == "firmware":
            if self.odometry_source != "external":
                raise ConfigError("parameter drive=firmware needs odometry_source=external (the "
                                  "odometry node integrates the firmware's ticks), not %r"
                                  % (self.odometry_source,))
            if not self.serial_link:
                raise ConfigError("parameter drive=firmware needs serial_link (a path)")
        self.battery_rate = check("battery_rate", self.battery_rate, 0.0, self.physics_rate,
                                  low_open=True)
        self.charging_config()
        self.battery_config()
        for name in ("odometry_frame", "robot_base_frame", "world_frame", "camera_frame"):
            if not isinstance(getattr(self, name), str) or not getattr(self, name):
                raise ConfigError("parameter %s=%r is not a frame name"
                                  % (name, getattr(self, name)))
        self.pace = check("pace", self.pace, 0.0, 1000.0)
        if not isinstance(self.lockstep, bool):
            raise ConfigError("parameter lockstep=%r is not true/false" % (self.lockstep,))
        self.lockstep_timeout = check("lockstep_timeout", self.lockstep_timeout, 0.0, 60.0,
                                      low_open=True)
        self.startup_timeout = check("startup_timeout", self.startup_timeout, 0.0)
        if self.lockstep_latency not in (0, 1) or isinstance(self.lockstep_latency, bool):
            raise ConfigError("parameter lockstep_latency=%r must be 0 or 1"
                              % (self.lockstep_latency,))

    def charging_config(self):
        return charger.ChargingConfig(self.charge_tolerance, self.charge_heading_tolerance,
                                       self.charge_stop_speed, self.charge_stop_turn_rate)

    def battery_config(self):
        return charger.BatteryConfig(self.battery_initial, self.battery_charge_rate,
                                      self.battery_discharge_rate, self.battery_voltage_empty,
                                      self.battery_voltage_full, self.battery_charge_voltage_rise)


def _covariance():
    c = [0.0] * 36
    for i, v in enumerate(ODOM_COVARIANCE_DIAGONAL):
        c[7 * i] = v
    return c


class BridgeNode:
    """Steps the world and publishes it; ``spin()`` runs until shutdown."""

    def __init__(self):
        self.cfg = cfg = params.load(BridgeConfig, subspaces=("drive_chain",))
        self.chain = None
        if cfg.drive == "firmware":
            self.chain = params.load(DriveChainConfig, namespace="~drive_chain/")
        self.world = World(cfg)
        try:
            self.world.frame_in_base(cfg.robot_base_frame)
        except KeyError:
            self.world.close()
            raise ConfigError("parameter robot_base_frame=%r is not a frame of %s"
                              % (cfg.robot_base_frame, cfg.robot_urdf))
        sep, diameter = self.world.urdf_wheel_geometry()
        if (abs(sep - cfg.wheel_separation) > GEOMETRY_MISMATCH
                or abs(diameter - cfg.wheel_diameter) > GEOMETRY_MISMATCH):
            rospy.logwarn("pybullet_bridge: wheel_separation %.4f m / wheel_diameter %.4f m differ "
                          "from the URDF's %.4f m / %.4f m: commands and encoder odometry will be "
                          "off", cfg.wheel_separation, cfg.wheel_diameter, sep, diameter)
        self._lock = threading.Lock()
        self._pending = None                # (v, w) received, not yet given to the world
        self._answered = threading.Event()  # lockstep: a cmd_vel arrived after the frame
        self._stopping = False
        self._last_stamp = None             # [s] sim time the state topics last went out
        self._offset = 0.0                  # [s] sim time - world time (the lockstep start wait)
        self._contact = False
        self._contact_sent = False
        self._first_cmd = True
        self._commanded = False             # the world's last command was still active
        self._covariance = _covariance()
        self._outstanding = None            # [s] stamp of a frame whose answer is still to act
        self._held = []                     # state messages held back until that answer came
        self._start_seen = False            # the lockstep start frame has reached a subscriber
        self._encoders_since_frame = 0      # firmware wheel_encoder messages since that frame
        self.firmware = None
        self._mcu_base = 0.0                # [s] firmware time - world time
        self._clock_sent = None             # [s] the last /clock published
        self._firmware_expired = 0
        if cfg.drive == "firmware":
            try:
                self.firmware = FirmwareDrive(self.chain, cfg.firmware_harness, cfg.firmware_elf,
                                              cfg.serial_link)
            except Exception:
                self.world.close()
                raise
            self.world.set_wheel_torques((0.0, 0.0), self.chain.friction_torque)
            rospy.loginfo("pybullet_bridge: drive firmware: %s on simavr, serial line at %s, "
                          "supply %.2f V, dead band %.0f PWM", cfg.firmware_elf, cfg.serial_link,
                          self.chain.supply_voltage, self.chain.deadband_pwm)

        self.clock_pub = sync_publisher("/clock", Clock)
        self.odom_pub = sync_publisher("odom", Odometry)
        self.joint_pub = sync_publisher("joint_states", JointState)
        self.truth_pub = sync_publisher("ground_truth/odom", Odometry)
        # latched, on change only: a Bool per state update cost a write per subscriber
        self.contact_pub = rospy.Publisher("ground_truth/contact", Bool, queue_size=1, latch=True)
        self.battery_pub = sync_publisher("battery_state", BatteryState)
        self.charging_pub = rospy.Publisher("ground_truth/charging", Bool, queue_size=1, latch=True)
        self.charging = cfg.charging_config()
        self.battery = charger.Battery(cfg.battery_config())
        self._charging_dock = ""            # id of the dock the robot charges on, None: none
        self.image_pub = sync_publisher("camera/image_raw", Image)
        self.info_pub = sync_publisher("camera/camera_info", CameraInfo)
        self.tf_pub = sync_publisher("/tf", TFMessage)  # what tf2_ros's broadcaster does
        self.tf_static = tf2_ros.StaticTransformBroadcaster()
        self.camera_info = self._camera_info()
        self.timeouts = WallTimeouts()
        self.stages = StageTimer(window=LATENCY_WINDOW)  # wall time per camera frame, by stage
        self._sent = None                   # [s] perf_counter when the last frame went out
        # [s] wall clock from a frame to its cmd_vel, the last LATENCY_WINDOW (a long run
        # must not grow)
        self.latencies = collections.deque(maxlen=LATENCY_WINDOW)
        self._moves = []                    # ~reset / ~teleport requests for the main loop
        rospy.on_shutdown(self._on_shutdown)
        # tcp_nodelay: small messages on the lockstep path must not wait for Nagle's algorithm
        self.cmd_sub = rospy.Subscriber("cmd_vel", Twist, self._on_cmd, queue_size=1, tcp_nodelay=True)
        self.reset_srv = rospy.Service("~reset", Trigger, self._on_reset)
        self.teleport_srv = rospy.Service("~teleport", Teleport, self._on_teleport)
        rospy.loginfo("pybullet_bridge: world ready, robot at (%.3f m, %.3f m, %.3f rad), camera "
                      "%dx%d at %.1f Hz, odometry from %s, lockstep %s, pace %g",
                      cfg.start_x, cfg.start_y, cfg.start_yaw, cfg.camera_width, cfg.camera_height,
                      cfg.camera_rate, cfg.odometry_source, cfg.lockstep, cfg.pace)

    # ---- input ----------------------------------------------------------------------------
    def _on_cmd(self, msg):
        v, w = msg.linear.x, msg.angular.z
        sent, self._sent = self._sent, None
        if sent is not None:
            self.latencies.append(time.perf_counter() - sent)
        self._answered.set()  # any message answers a frame, even one that is then ignored
        if not geometry.all_finite(v, w):
            rospy.logwarn_throttle(params.WARN_PERIOD, "pybullet_bridge: received NaN/inf in cmd_vel "
                                   "(%r, %r): ignored" % (v, w))
            return
        with self._lock:
            self._pending = (v, w)

    def _on_reset(self, _req):
        ok, message = self._move(None)
        return TriggerResponse(success=ok, message=message)

    def _on_teleport(self, req):
        if not (geometry.all_finite(req.x, req.y, req.yaw)
                and abs(req.x) <= 20.0 and abs(req.y) <= 20.0):
            return TeleportResponse(success=False, message="pose (%r, %r, %r) is not finite or "
                                    "not within 20 m of the origin" % (req.x, req.y, req.yaw))
        ok, message = self._move((req.x, req.y, req.yaw))
        return TeleportResponse(success=ok, message=message)

    def _move(self, pose):
        """A reset (pose None) or teleport (x, y, yaw) done by the main loop between two
        steps (_do_moves); waits for it up to MOVE_TIMEOUT of wall clock. (ok, message)."""
        done = {"event": threading.Event(), "message": ""}
        with self._lock:
            self._moves.append((pose, done))
        if not done["event"].wait(MOVE_TIMEOUT) or self._stopping:
            with self._lock:
                if (pose, done) in self._moves:
                    self._moves.remove((pose, done))
            return False, "the simulation did not step within %.0f s" % MOVE_TIMEOUT
        return True, done["message"]

    def _do_moves(self, t):
        """The main loop, between two steps at sim time t [s]: the ~reset / ~teleport requests.
        The pending cmd_vel is dropped and the wheels stop (the world's teleport/reset)."""
        with self._lock:
            moves, self._moves = self._moves, []
            self._pending = None
        for pose, done in moves:
            if pose is None:
                self.world.reset()
                self.battery = charger.Battery(self.cfg.battery_config())
                pose = (self.cfg.start_x, self.cfg.start_y, self.cfg.start_yaw)
                what = "reset to the start state"
            else:
                self.world.teleport(*pose)
                what = "teleported"
            done["message"] = "%s: base_link at (%.3f m, %.3f m, %.3f rad) at t=%.3f s" % (
                what, pose[0], pose[1], pose[2], t)
            rospy.loginfo("pybullet_bridge: %s", done["message"])
            done["event"].set()

    def _on_shutdown(self):
        self._stopping = True
        self._answered.set()  # wake a lockstep wait

    # ---- main loop ------------------------------------------------------------------------
    def spin(self):
        cfg, world = self.cfg, self.world
        pacer = Pacer(cfg.pace)
        half = 0.5 * world.dt  # events are due when sim time is within half a step of them
        next_update, next_camera, next_battery = 0.0, 0.0, 0.0
        try:
            self._publish_static()
            if cfg.lockstep:
                # the start frame was one camera period before t0: the run's frames follow it
                t0 = self._await_pipeline()
                next_camera, next_update, next_battery = t0, t0, t0
            stages = self.stages
            firmware = self.firmware is not None
            while not (self._stopping or rospy.is_shutdown()):
                t = world.time + self._offset
                if self._moves:
                    self._do_moves(t)
                frame, update = t >= next_camera - half, t >= next_update - half
                if frame or update:
                    # /clock only when something is stamped: a publish per physics step cost
                    # 0.5 ms each, a third of the lockstep loop (measured, 8 subscribers)
                    stages.start("clock")
                    self._publish_clock(t)
                if t >= next_battery - half:
                    # before the frame of the same stamp: the pipeline judges a frame with the
                    # charging of its time, so that must be on its way first
                    next_battery += 1.0 / cfg.battery_rate
                    self._publish_battery(t)
                if frame:
                    stages.cycle()
                    next_camera += 1.0 / cfg.camera_rate
                    # the image of t does not depend on the answer still to come (it acts
                    # from t on): drawn while the pipeline works on the last frame
                    rgb = self._render()
                    if self._outstanding is not None:  # latency 1: the last answer acts now
                        self._wait_answer(self._outstanding)
                        self._outstanding = None
                        self._send_held()
                        self._apply_pending(t)
                    stages.start("state")
                    self._publish_state(t)
                    seen = self._publish_frame(t, rgb)
                    if seen and cfg.lockstep:
                        if cfg.lockstep_latency or firmware:
                            self._outstanding, self._encoders_since_frame = t, 0
                        else:
                            self._wait_answer(t)
                if update:
                    next_update += 1.0 / cfg.update_rate
                    stages.start("state")
                    if self._outstanding is not None and not firmware:
                        self._held += self._state_messages(t)
                    else:
                        self._publish_state(t)
                if not (cfg.lockstep and cfg.lockstep_latency):
                    self._apply_pending(t)
                if firmware:
                    stages.start("firmware")
                    self._drive_firmware(self._mcu_base + world.time, t)
                stages.start("physics")
                world.step()
                stages.stop()
                if not firmware:
                    self._log_command_timeout(t)
                delay = pacer.update(world.time, time.monotonic())
                if delay > 0.0:
                    time.sleep(delay)
        except (rospy.ROSException, RuntimeError):
            if not (self._stopping or rospy.is_shutdown()):
                raise  # a publisher (or the firmware's harness) closed by the shutdown is not an error
        finally:
            world.stop()
            world.close()
            if self.firmware is not None:
                self.firmware.close()
            self._log_costs()
            rospy.loginfo("pybullet_bridge: wheels stopped, pybullet disconnected at t=%.3f s",
                          world.time)

    def _log_command_timeout(self, t):
        """Warn when the last cmd_vel has timed out (cmd_timeout) and the wheels stop on it."""
        active = self.world.command_active()
        if self._commanded and not active:
            rospy.logwarn("pybullet_bridge: no cmd_vel for cmd_timeout %.2f s: wheels stopped at "
                          "t=%.3f s" % (self.cfg.cmd_timeout, t))
        self._commanded = active

    def _log_costs(self):
        """Log where the wall time of a camera frame went, and the pipeline's latency."""
        cost = self.stages.summary()
        if cost:
            rospy.loginfo("pybullet_bridge: wall time per camera frame [ms] median/mean: %s"
                          % ", ".join("%s %.2f/%.2f" % (k, m, a) for k, (m, a) in cost.items()))
        if self.latencies:
            rospy.loginfo("pybullet_bridge: pipeline latency, frame out to its cmd_vel [ms] "
                          "median/mean: %.2f/%.2f (the last %d frames)"
                          % (1e3 * np.median(self.latencies), 1e3 * np.mean(self.latencies),
                             len(self.latencies)))

    def _await_pipeline(self):
        """Lockstep start: keep the world frozen in its start state and send its first frame
        again (with the state it needs) every lockstep_timeout until the pipeline answers, so
        that every run starts the same way however long the other nodes take to come up.
        Meanwhile the clock moves on (robot_state_publisher and rospy timers need it to move),
        but slower and slower, below LOCKSTEP_START: the run itself always starts at sim time
        LOCKSTEP_START, so every stamp of a run is the same number, to the last digit, however
        long the start took. The first frame (and the state it needs) is stamped one camera
        period before LOCKSTEP_START however often it is sent (the ideal drive; with the
        firmware drive each copy carries the clock's time, as the host stamps the firmware's
        odometry with the clock), so the pipeline sees one frame,
        at one stamp, whatever the start took (a node that gets it twice answers the repeat
        without a second control cycle). Ground truth is not published while waiting. Returns
        the sim time [s] the run starts at."""
        wall0 = time.monotonic()
        mcu = [0.0]  # [s] firmware time during the start (the world stands still)
        # [s] the start frame's stamp (half LOCKSTEP_START for a camera slower than 1 Hz)
        first = max(0.5 * LOCKSTEP_START, LOCKSTEP_START - 1.0 / self.cfg.camera_rate)
        tf_listeners = -1  # /tf's subscribers when the start state last went out
        while not (self._stopping or rospy.is_shutdown()):
            waited = time.monotonic() - wall0
            clock = first + (LOCKSTEP_START - first) * waited / (waited + 1.0)
            self._publish_clock(clock)
            if self.firmware is not None:
                # the host stamps the firmware's odometry with the clock: the pipeline finds
                # it only at the clock's own times, so each start frame is stamped with it
                answered = self._preroll_firmware(clock, mcu, wall0)
            else:
                if self.tf_pub.get_num_connections() != tf_listeners:
                    # a tf listener that came after the start state went out has not got it,
                    # and without it cannot answer the start frame: send it again (one that
                    # has it ignores it, with tf2's TF_REPEATED_DATA warning)
                    tf_listeners = self.tf_pub.get_num_connections()
                    self._last_stamp = None
                self._publish_state(first, truth=False)
                seen = self._publish_frame(first, again=self._start_seen)
                self._start_seen = self._start_seen or seen
                answered = seen and self._wait_answer(first, warn=False)
            if answered or waited > self.cfg.startup_timeout:
                if answered:
                    rospy.loginfo("pybullet_bridge: the pipeline answered the first frame after "
                                  "%.1f s: the run starts at t=%.3f s" % (waited, LOCKSTEP_START))
                else:
                    rospy.logwarn("pybullet_bridge: no answer to the first frame within %.0f s: "
                                  "sim time starts anyway" % self.cfg.startup_timeout)
                self._offset = LOCKSTEP_START - self.world.time
                self._mcu_base = mcu[0] - self.world.time
                self._apply_pending(LOCKSTEP_START)
                return LOCKSTEP_START
            if self.image_pub.get_num_connections() == 0:
                time.sleep(self.cfg.lockstep_timeout)
        return self.world.time

    def _preroll_firmware(self, t, mcu, wall0):
        """The firmware drive's start, the world frozen: the firmware boots (FIRMWARE_BOOT),
        waits for the host to open the line, and runs until the host's chain answers its
        wheel_encoder and the pipeline answers a frame (at sim time t [s]); then on to
        FIRMWARE_PHASE after a wheel_encoder. ``mcu[0]``: the firmware time [s], advanced here.
        True when the run may start."""
        fw, dt = self.firmware, self.world.dt
        if not fw.chain_up:
            deadline = time.monotonic() + self.cfg.lockstep_timeout
            while not fw.chain_up and time.monotonic() < deadline and not self._stopping:
                if mcu[0] >= FIRMWARE_BOOT and not fw.host_seen:
                    fw.poll(0.05)  # the firmware waits with its clock held: the same each run
                    continue
                mcu[0] += dt
                self._drive_firmware(mcu[0], preroll=True)
            if not fw.chain_up:
                return False
            rospy.loginfo("pybullet_bridge: firmware chain up after %.1f s (firmware time "
                          "%.3f s)" % (time.monotonic() - wall0, mcu[0]))
        self._publish_state(t, truth=False)
        if not self._publish_frame(t):
            time.sleep(0.05)
            return False
        deadline = time.monotonic() + self.cfg.lockstep_timeout
        while not self._answered.is_set() and time.monotonic() < deadline and not self._stopping:
            mcu[0] += dt  # the firmware and its host go on: the pipeline needs their odom
            self._drive_firmware(mcu[0], preroll=True)
        if not self._answered.is_set():
            return False
        while not self._stopping:
            since = mcu[0] - fw.last_encoder_time
            if fw.last_encoder_time >= 0 and abs(since - FIRMWARE_PHASE) <= 0.5 * dt:
                return True
            mcu[0] += dt
            self._drive_firmware(mcu[0], preroll=True)
        return False

    def _publish_clock(self, t):
        """/clock at t [s], once per value; True when it went out now."""
        if self._clock_sent == t:
            return False
        self._clock_sent = t
        self.clock_pub.publish(Clock(clock=sec_to_stamp(t)))
        return True

    def _clock_before_bytes(self, t):
        """Firmware drive: the host stamps the firmware's messages with its clock when they
        arrive; the clock and the bytes reach it on two channels (TCP, pty), so give the
        clock a head start (CLOCK_LEAD) or the stamp may be the previous one."""
        if self._publish_clock(t):
            time.sleep(CLOCK_LEAD)

    def _drive_firmware(self, t_mcu, t=None, preroll=False):
        """One firmware step to its time t_mcu [s] (sim time t [s]); the motor torques go to
        the world. The host gets the clock of t before the firmware's bytes: it stamps them."""
        fw, world = self.firmware, self.world
        angles, speeds = world.wheel_states()
        torques = fw.update(t_mcu, angles, speeds, self.battery.voltage,
                            count_waits=not preroll, before_answer=self._before_host_answer,
                            reply_timeout=PREROLL_REPLY_TIMEOUT if preroll else None,
                            before_send=None if t is None else lambda: self._clock_before_bytes(t))
        world.set_wheel_torques(torques, self.chain.friction_torque)
        if fw.expired > self._firmware_expired:
            self._firmware_expired = fw.expired
            self.timeouts.expired("no answer from the host to the firmware within %.1f s at "
                                  "firmware time %.3f s: the firmware went on (lockstep)"
                                  % (self.chain.reply_timeout, t_mcu))

    def _before_host_answer(self, topics):
        """Firmware drive: the firmware's frames about to go to the host will be answered on
        ``topics``. Before the second wheel_encoder after a camera frame goes out, the answer to
        that frame must be in: so the PI controller's step on it always uses that frame's
        cmd_vel (the first one gives the docking node the odom at the frame's stamp)."""
        if self._outstanding is None or self.firmware.topics.get(COMMAND_TOPIC) not in topics:
            return
        self._encoders_since_frame += 1
        if self._encoders_since_frame >= 2:
            self._wait_answer(self._outstanding)
            self._outstanding = None

    def _apply_pending(self, t):
        """Give the world the last cmd_vel received, if any."""
        with self._lock:
            pending, self._pending = self._pending, None
        if pending is not None:
            self.world.set_command(*pending)
            if self._first_cmd:
                rospy.loginfo("pybullet_bridge: first cmd_vel at t=%.3f s", t)
                self._first_cmd = False

    def _render(self):
        """The camera image of the world as it is now (H, W, 3 uint8)."""
        self.stages.start("render")
        rgb = self.world.render()
        self.stages.stop()
        return rgb

    def _publish_frame(self, t, rgb=None, again=False):
        """Publish the frame at sim time t [s] (``rgb``: its image, rendered here if None);
        True when someone subscribes (so an answer will come). ``again``: the frame was sent
        before (the lockstep start's): an answer to an earlier copy, however late, answers it
        too (the pipeline answers each stamp once)."""
        stamp = sec_to_stamp(t)
        if rgb is None:
            rgb = self._render()
        self.stages.start("image_publish")
        image = numpy_to_image(rgb, "rgb8", stamp, self.cfg.camera_frame)
        self.camera_info.header.stamp = stamp
        if not again:
            self._answered.clear()  # only a cmd_vel from now on answers this frame
        self.info_pub.publish(self.camera_info)  # first: a detector has it when the image comes
        self.image_pub.publish(image)
        self._sent = time.perf_counter()
        self.stages.stop()
        # nobody sees the frame (the pipeline is not up yet): nobody can answer it
        return self.image_pub.get_num_connections() > 0

    def _wait_answer(self, t, warn=True):
        """Lockstep: wait (wall clock, at most lockstep_timeout) for the cmd_vel answering the
        frame at sim time t [s]. An expired wait is counted. True when answered."""
        self.stages.start("answer_wait")
        answered = self._answered.wait(self.cfg.lockstep_timeout)
        self.stages.stop()
        if not answered and warn and not self._stopping:
            self.timeouts.expired("no cmd_vel within %.1f s of the frame at t=%.3f s: sim time "
                                  "went on (lockstep)" % (self.cfg.lockstep_timeout, t))
        return answered

    # ---- output ---------------------------------------------------------------------------
    def _publish_static(self):
        cfg = self.cfg
        odom = (np.eye(4) if cfg.odometry_source == "world"
                else geometry.planar_transform(cfg.start_x, cfg.start_y, cfg.start_yaw))
        self.tf_static.sendTransform(
            [self._tf(0.0, cfg.world_frame, d.frame, d.T_world_station())
             for d in self.world.docks.values()]
            + [self._tf(0.0, cfg.world_frame, cfg.odometry_frame, odom)])

    def _publish_battery(self, t):
        """Charging from ground truth (autocharge.sim.charger), the battery, and their topics."""
        world = self.world
        receiver, base = world.receiver_pose(), world.base_pose()
        lin, ang = world.base_twist()
        # the receiver's speed: base_link's plus the turn's lever arm
        offset = base[:3, :3].T @ (receiver[:3, 3] - base[:3, 3])
        speed = float(np.linalg.norm((lin + np.cross(ang, offset))[:2]))
        yaw = float(np.arctan2(receiver[1, 0], receiver[0, 0]))
        dock = next((d.id for d in world.docks.values()
                     if charger.is_charging(self.charging, d, receiver[:2, 3], yaw, speed,
                                             float(ang[2]))), None)
        if dock != self._charging_dock:
            rospy.loginfo("pybullet_bridge: %s at t=%.3f s",
                          "charging on dock %s" % dock if dock else "not charging", t)
            self._charging_dock = dock
        self.charging_pub.publish(Bool(data=dock is not None))
        self.battery.update(t, dock is not None)
        msg = BatteryState(voltage=self.battery.voltage, percentage=self.battery.level,
                           present=True, current=float("nan"), charge=float("nan"),
                           capacity=float("nan"), design_capacity=float("nan"),
                           temperature=float("nan"),
                           power_supply_status=(BatteryState.POWER_SUPPLY_STATUS_CHARGING
                                                if dock else
                                                BatteryState.POWER_SUPPLY_STATUS_DISCHARGING),
                           power_supply_health=BatteryState.POWER_SUPPLY_HEALTH_GOOD,
                           power_supply_technology=BatteryState.POWER_SUPPLY_TECHNOLOGY_LIPO)
        msg.header.stamp = sec_to_stamp(t)
        msg.header.frame_id = "charging_link"
        if self.firmware is None:  # else the robot's firmware measures it (battery_monitor)
            self.battery_pub.publish(msg)

    def _publish_state(self, t, truth=True):
        for pub, msg in self._state_messages(t, truth):
            pub.publish(msg)

    def _send_held(self):
        """Publish the state held back while the pipeline answered a frame (lockstep)."""
        held, self._held = self._held, []
        for pub, msg in held:
            pub.publish(msg)

    def _state_messages(self, t, truth=True):
        """[(publisher, message)] of the world's state at sim time t [s]: odom's tf, odom,
        ground truth, joint_states, contact (on change). Lockstep holds back those of the
        times between a frame and its answer: a pipeline that looks up the odometry at the
        frame's stamp must find it as the newest, not between two others, where tf2
        interpolates (its slerp at fraction 0 differs from the sample in the last bits, and
        which case a lookup meets would depend on the machine's load)."""
        if self._last_stamp == t:  # once per stamp: tf2 rejects repeated stamps
            return []
        self._last_stamp = t
        out = []
        cfg, world = self.cfg, self.world
        stamp = sec_to_stamp(t)
        (ql, qr), (wl, wr) = world.wheel_states()
        pose = world.base_pose()
        lin, ang = world.base_twist()
        if cfg.odometry_source == "external":
            odom_pose = None
        elif cfg.odometry_source == "encoder":
            o = world.odometry
            odom_pose = geometry.transform((o.x, o.y, world.radius),
                                           geometry.quaternion_from_yaw(o.yaw))
            v, w = kinematics.body_twist(wl, wr, cfg.wheel_separation, world.radius)
            odom_lin, odom_ang = (v, 0.0, 0.0), (0.0, 0.0, w)
        else:
            odom_pose, odom_lin, odom_ang = pose, lin, ang
        # odom's child below base_link (the twist is base_link's: the same axes, and the
        # footprint's origin only differs by the roll and pitch rates times the axle height)
        if odom_pose is not None:
            odom_pose = odom_pose @ world.frame_in_base(cfg.robot_base_frame)
            out.append((self.tf_pub, TFMessage([self._tf(t, cfg.odometry_frame,
                                                          cfg.robot_base_frame, odom_pose)])))
            # a message nobody subscribes to is not built (in a headless run nobody reads odom:
            # the pipeline takes the odometry from tf)
            if self.odom_pub.get_num_connections():
                out.append((self.odom_pub, self._odometry(
                    stamp, cfg.odometry_frame, cfg.robot_base_frame, odom_pose, odom_lin, odom_ang,
                    self._covariance)))
        if truth and self.truth_pub.get_num_connections():
            out.append((self.truth_pub, self._odometry(stamp, cfg.world_frame, "base_link", pose,
                                                       lin, ang, [0.0] * 36)))
        if self.joint_pub.get_num_connections():
            js = JointState(name=["left_wheel_joint", "right_wheel_joint"], position=[ql, qr],
                            velocity=[wl, wr])
            js.header.stamp = stamp
            out.append((self.joint_pub, js))
        contact = world.in_contact()
        if contact != self._contact or not self._contact_sent:
            if contact != self._contact:
                rospy.loginfo("pybullet_bridge: robot %s the station at t=%.3f s",
                              "touches" if contact else "no longer touches", t)
            self._contact, self._contact_sent = contact, True
            out.append((self.contact_pub, Bool(data=contact)))
        return out

    @staticmethod
    def _odometry(stamp, frame, child, pose, lin, ang, covariance):
        msg = Odometry()
        msg.header.stamp = stamp
        msg.header.frame_id = frame
        msg.child_frame_id = child
        msg.pose.pose = matrix_to_pose(pose)
        msg.pose.covariance = covariance
        msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z = lin
        msg.twist.twist.angular.x, msg.twist.twist.angular.y, msg.twist.twist.angular.z = ang
        msg.twist.covariance = covariance
        return msg

    @staticmethod
    def _tf(t, parent, child, matrix):
        msg = TransformStamped()
        msg.header.stamp = sec_to_stamp(t)
        msg.header.frame_id = parent
        msg.child_frame_id = child
        msg.transform = matrix_to_transform(matrix)
        return msg

    def _camera_info(self):
        cfg, k = self.cfg, self.world.K
        info = CameraInfo(width=cfg.camera_width, height=cfg.camera_height,
                          distortion_model="plumb_bob", D=[0.0] * 5)
        info.header.frame_id = cfg.camera_frame
        info.K = [float(v) for v in k.flatten()]
        info.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
        info.P = [k[0, 0], 0.0, k[0, 2], 0.0, 0.0, k[1, 1], k[1, 2], 0.0, 0.0, 0.0, 1.0, 0.0]
        return info
