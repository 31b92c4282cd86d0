"""The bridge's schedule in sim time (no ROS): what is due at each physics step, and when the
pipeline's answer to a camera frame must be awaited.

The bridge node (autocharge.ros.bridge_node) steps the world at the physics rate and asks this
class, at each step's sim time t [s], what to do; it does the I/O. Events are due when t is
within half a physics step of their time (float sums of periods never land exactly on a step).

Lockstep (``lockstep``): after a camera frame that reached a subscriber, sim time waits for
the cmd_vel answering it. ``latency`` 0: at once, before the world steps on; 1: at the next
frame (the world runs on meanwhile, the answer acts from that frame's time on), and the state
of the times between is held back until the answer is in. The firmware drive always waits late,
never holds state back, and must have the answer before the second wheel_encoder after the
frame goes to the host (the PI controller's step on it then uses that frame's cmd_vel).

The start: the world stands still until the pipeline answers a first frame, stamped one camera
period before LOCKSTEP_START, while the clock creeps towards LOCKSTEP_START; the run proper
starts there, so every stamp of a run is the same number however long the start took.
"""
import dataclasses

LOCKSTEP_START = 1.0  # [s] sim time a lockstep run starts at, whatever the start-up took
#                      (its start frame is stamped one camera period before)


@dataclasses.dataclass
class Due:
    """What a physics step carries (in this order): /clock, battery, camera frame, state."""
    clock: bool
    battery: bool
    frame: bool
    update: bool


class LockstepScheduler:
    """The bridge's timetable and lockstep bookkeeping; ``due(t)`` once per physics step.

    ``dt``: physics step [s]; ``camera_rate``, ``update_rate``, ``battery_rate`` [Hz];
    ``lockstep`` (bool), ``latency`` (0 or 1 frames), ``firmware``: the firmware drive.
    ``outstanding``: stamp [s] of the frame whose answer is still to be awaited, or None.
    """

    def __init__(self, dt, camera_rate, update_rate, battery_rate, lockstep=False, latency=1,
                 firmware=False):
        self.half = 0.5 * dt  # [s] events are due when sim time is within half a step of them
        self.camera_period = 1.0 / camera_rate
        self.update_period = 1.0 / update_rate
        self.battery_period = 1.0 / battery_rate
        self.lockstep = lockstep
        self.latency = latency
        self.firmware = firmware
        self.next_camera = self.next_update = self.next_battery = 0.0  # [s]
        self.outstanding = None
        self.start_seen = False  # the start frame has reached a subscriber
        self._encoders = 0       # firmware wheel_encoder messages since the outstanding frame

    # ---- the start ------------------------------------------------------------------------
    def start_stamp(self):
        """[s] the start frame's stamp: one camera period before LOCKSTEP_START (half
        LOCKSTEP_START for a camera slower than 1 Hz)."""
        return max(0.5 * LOCKSTEP_START, LOCKSTEP_START - self.camera_period)

    def start_clock(self, waited):
        """[s] /clock after ``waited`` [s] of wall clock at the start: it must move
        (robot_state_publisher and rospy timers need it to), ever slower, below LOCKSTEP_START."""
        first = self.start_stamp()
        return first + (LOCKSTEP_START - first) * waited / (waited + 1.0)

    def start_frame_sent(self, seen):
        """The start frame went out; ``seen``: a subscriber had it. Later copies are sent as
        repeats (``start_seen``): an answer to any copy answers them all."""
        self.start_seen = self.start_seen or seen

    def start(self, t0):
        """The run starts at sim time ``t0`` [s]: the start frame was one period before, the
        run's frames, state and battery updates follow from t0 on."""
        self.next_camera = self.next_update = self.next_battery = t0

    # ---- the run --------------------------------------------------------------------------
    def due(self, t):
        """What the physics step at sim time ``t`` [s] carries; the due events are scheduled
        one period on. /clock only when something is stamped (a publish per physics step cost
        a third of the lockstep loop); the battery before the frame of the same stamp (the
        pipeline judges a frame with the charging of its time)."""
        frame, update = t >= self.next_camera - self.half, t >= self.next_update - self.half
        battery = t >= self.next_battery - self.half
        if battery:
            self.next_battery += self.battery_period
        if frame:
            self.next_camera += self.camera_period
        if update:
            self.next_update += self.update_period
        return Due(frame or update, battery, frame, update)

    def answer_before_frame(self):
        """At a frame, after its image is drawn (it does not depend on the answer still to
        come): the stamp [s] of the earlier frame whose answer must be awaited now (then the
        held state goes out and the answer acts), or None."""
        stamp, self.outstanding = self.outstanding, None
        return stamp

    def frame_sent(self, t, seen):
        """The frame at ``t`` [s] went out (``seen``: a subscriber had it, an answer will come).
        True when its answer must be awaited at once (lockstep latency 0, ideal drive)."""
        if not (seen and self.lockstep):
            return False
        if self.latency or self.firmware:
            self.outstanding, self._encoders = t, 0
            return False
        return True

    def hold_state(self):
        """True when the state of this step is held back until the outstanding answer is in."""
        return self.outstanding is not None and not self.firmware

    @property
    def apply_each_step(self):
        """True when the last cmd_vel received acts at every step, not only at frames."""
        return not (self.lockstep and self.latency)

    def encoder_sent(self):
        """Firmware drive: a wheel_encoder is about to go to the host. The stamp [s] of the frame
        whose answer must be awaited before it (the second since that frame: the first gives
        the docking node the odometry at the frame's stamp), or None."""
        if self.outstanding is None:
            return None
        self._encoders += 1
        if self._encoders < 2:
            return None
        stamp, self.outstanding = self.outstanding, None
        return stamp
