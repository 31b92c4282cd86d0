"""The lockstep start of the pybullet bridge (autocharge.ros.bridge_node): the world frozen
in its start state until the pipeline answers its first frame, so every run starts the same
way however long the other nodes take to come up (the schedule: autocharge.sim.lockstep)."""
import time

import rospy

from autocharge.sim.lockstep import LOCKSTEP_START

FIRMWARE_BOOT = 0.2        # [s] firmware time run before the host is waited for (its setup())
FIRMWARE_PHASE = 0.05      # [s] the run starts this long after a wheel_encoder message of the
#                            firmware: the same phase of its 100 ms period in every run


class LockstepStart:
    """``run()`` holds a BridgeNode ``node``'s world at its start until the pipeline answers;
    returns the sim time [s] the run starts at."""

    def __init__(self, node):
        self.node = node

    def run(self):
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
        first = self.node.schedule.start_stamp()
        tf_listeners = -1  # /tf's subscribers when the start state last went out
        while not (self.node._stopping or rospy.is_shutdown()):
            waited = time.monotonic() - wall0
            clock = self.node.schedule.start_clock(waited)
            self.node._publish_clock(clock)
            if self.node.firmware is not None:
                # the host stamps the firmware's odometry with the clock: the pipeline finds
                # it only at the clock's own times, so each start frame is stamped with it
                answered = self._preroll_firmware(clock, mcu, wall0)
            else:
                if self.node.state.tf_pub.get_num_connections() != tf_listeners:
                    # a tf listener that came after the start state went out has not got it,
                    # and without it cannot answer the start frame: send it again (one that
                    # has it ignores it, with tf2's TF_REPEATED_DATA warning)
                    tf_listeners = self.node.state.tf_pub.get_num_connections()
                    self.node.state.resend()
                self.node.state.publish(first, truth=False)
                seen = self.node._publish_frame(first, again=self.node.schedule.start_seen)
                self.node.schedule.start_frame_sent(seen)
                answered = seen and self.node._wait_answer(first, warn=False)
            if answered or waited > self.node.cfg.startup_timeout:
                if answered:
                    rospy.loginfo("pybullet_bridge: the pipeline answered the first frame after "
                                  "%.1f s: the run starts at t=%.3f s" % (waited, LOCKSTEP_START))
                else:
                    rospy.logwarn("pybullet_bridge: no answer to the first frame within %.0f s: "
                                  "sim time starts anyway" % self.node.cfg.startup_timeout)
                self.node._offset = LOCKSTEP_START - self.node.world.time
                self.node._mcu_base = mcu[0] - self.node.world.time
                self.node._apply_pending(LOCKSTEP_START)
                return LOCKSTEP_START
            if self.node.image_pub.get_num_connections() == 0:
                time.sleep(self.node.cfg.lockstep_timeout)
        return self.node.world.time

    def _preroll_firmware(self, t, mcu, wall0):
        """The firmware drive's start, the world frozen: the firmware boots (FIRMWARE_BOOT),
        waits for the host to open the line, and runs until the host's chain answers its
        wheel_encoder and the pipeline answers a frame (at sim time t [s]); then on to
        FIRMWARE_PHASE after a wheel_encoder. ``mcu[0]``: the firmware time [s], advanced here.
        True when the run may start."""
        fw, dt = self.node.firmware, self.node.world.dt
        if not fw.chain_up:
            deadline = time.monotonic() + self.node.cfg.lockstep_timeout
            while not fw.chain_up and time.monotonic() < deadline and not self.node._stopping:
                if mcu[0] >= FIRMWARE_BOOT and not fw.host_seen:
                    fw.poll(0.05)  # the firmware waits with its clock held: the same each run
                    continue
                mcu[0] += dt
                self.node._drive_firmware(mcu[0], preroll=True)
            if not fw.chain_up:
                return False
            rospy.loginfo("pybullet_bridge: firmware chain up after %.1f s (firmware time "
                          "%.3f s)" % (time.monotonic() - wall0, mcu[0]))
        self.node.state.publish(t, truth=False)
        if not self.node._publish_frame(t):
            time.sleep(0.05)
            return False
        deadline = time.monotonic() + self.node.cfg.lockstep_timeout
        while not self.node._answered.is_set() and time.monotonic() < deadline and not self.node._stopping:
            mcu[0] += dt  # the firmware and its host go on: the pipeline needs their odom
            self.node._drive_firmware(mcu[0], preroll=True)
        if not self.node._answered.is_set():
            return False
        while not self.node._stopping:
            since = mcu[0] - fw.last_encoder_time
            if fw.last_encoder_time >= 0 and abs(since - FIRMWARE_PHASE) <= 0.5 * dt:
                return True
            mcu[0] += dt
            self.node._drive_firmware(mcu[0], preroll=True)
        return False
