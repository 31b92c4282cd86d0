"""The custom robot's low-level chain in the simulation: the real firmware in lockstep.

``drive: firmware`` (config/sim.yaml): the pybullet wheels are driven by a model of the L298N and
the DC gear motors from the PWM and direction pins of the firmware ELF, which runs unchanged on a
simulated ATmega328P (simavr, ``firmware/sim/base_cosim``); its encoder pins see the edges of the
pybullet wheels' rotation through a slotted disc, its A0 pin the battery through a divider, and its
UART talks rosserial over a pty to the host's real serial_bridge. Thesis 5.2 (hardware), 5.4.1
(encoders), 5.4.3 (PI), 6.1 (why the real robot failed: dead band, slip, slow speeds).

Co-simulation in lockstep: the MCU runs only when ``FirmwareDrive.update`` is called, up to the
cycle of the physics time it is given (16 MHz cycles, so the firmware's millis() is the
simulation's clock). The serial line is held in step too: after every frame of the firmware that
the host answers (a time request; a ``wheel_encoder`` message, which the host's odometry and PI
controller answer with one ``motor_pwm``), ``send`` waits on the wall clock for that answer
before the MCU goes on, and the answer reaches the UART at the next step. So the host's speed
does not change what the firmware sees; the waits are bounded (``reply_timeout``) and ``send``
returns how many expired. ``update`` returns the firmware's bytes before they go out, so the
caller can do first what the host must have before them (the bridge: the clock, and the
lockstep answer to a camera frame).

No ROS here: the bridge node (autocharge.ros.bridge_node) calls it.
"""
import dataclasses
import math
import os
import random
import select
import subprocess
import time
import tty

from autocharge.config import ConfigError, check
from autocharge.rosserial import codec, messages

F_CPU = 16000000              # [Hz] the UNO's clock
OVERSHOOT = 64                # [cycles] a step may end this far past its target (one instruction
#                               or interrupt entry)
ADC_MAX_MV = 5000             # [mV] analogRead's reference (AVcc) on the UNO
ENCODER_TOPIC = "wheel_encoder"  # device publisher the host answers ...
COMMAND_TOPIC = "motor_pwm"      # ... with one message of this device subscriber


@dataclasses.dataclass
class DriveChainConfig:
    """The robot's drive chain: battery, L298N, motors, encoders, serial link.

    Motor model per wheel (DC motor at the wheel, gear included; electrical time constant
    neglected against the mechanical one):
      V = (supply_voltage - driver_drop) * duty / 255 * direction     L298N output [V]
      I = clamp((V - motor_constant * w) / motor_resistance, +-current_limit)    [A]
      torque = motor_constant * I * gain  (gain 1 left, right_motor_gain right)  [N m]
    and a Coulomb friction of friction_torque [N m] in the wheel joint (gearbox), which the
    motor has to overcome before the wheel turns: the dead band is
    255 * motor_resistance * friction_torque / motor_constant / (supply_voltage - driver_drop)
    [PWM] (195 at 4.8 V with the defaults: the thesis's motors started at 190-200, thesis 6.1).
    """
    supply_voltage: float = 4.8      # [V] motor supply at the L298N (thesis: 4 x 1.2 V NiMH)
    driver_drop: float = 2.0         # [V] L298N voltage drop (two bipolar switches)
    motor_constant: float = 0.2      # [N m/A] = [V s/rad] at the wheel, gear included
    motor_resistance: float = 7.5    # [ohm] armature resistance
    friction_torque: float = 0.057   # [N m] Coulomb friction at the wheel (gearbox)
    current_limit: float = 2.0       # [A] L298N channel limit: the torque limit is k * this
    right_motor_gain: float = 0.95   # [-] right motor's torque per amp against the left's
    encoder_slots: int = 20          # slots per disc revolution (both edges counted: 2 x this)
    missed_slot_probability: float = 0.0  # [-] chance the sensor misses a slot (2 edges)
    battery_divider: float = 0.5     # [-] A0 voltage / battery voltage (10k / 10k)
    reply_timeout: float = 1.0       # [s] wall clock: longest wait for the host's answer
    seed: int = 0                    # seed of the missed slots

    def __post_init__(self):
        self.supply_voltage = check("supply_voltage", self.supply_voltage, 0.0, 48.0)
        self.driver_drop = check("driver_drop", self.driver_drop, 0.0, 10.0)
        self.motor_constant = check("motor_constant", self.motor_constant, 0.0, 10.0,
                                    low_open=True)
        self.motor_resistance = check("motor_resistance", self.motor_resistance, 0.0, 1000.0,
                                      low_open=True)
        self.friction_torque = check("friction_torque", self.friction_torque, 0.0, 10.0)
        self.current_limit = check("current_limit", self.current_limit, 0.0, 100.0,
                                   low_open=True)
        self.right_motor_gain = check("right_motor_gain", self.right_motor_gain, 0.0, 10.0,
                                      low_open=True)
        if (isinstance(self.encoder_slots, bool) or not isinstance(self.encoder_slots, int)
                or not 1 <= self.encoder_slots <= 1000):
            raise ConfigError("parameter encoder_slots=%r must be a whole number 1..1000"
                              % (self.encoder_slots,))
        self.missed_slot_probability = check("missed_slot_probability",
                                             self.missed_slot_probability, 0.0, 1.0)
        self.battery_divider = check("battery_divider", self.battery_divider, 0.0, 1.0,
                                     low_open=True)
        self.reply_timeout = check("reply_timeout", self.reply_timeout, 0.0, 60.0, low_open=True)

    @property
    def deadband_pwm(self):
        """[PWM] the duty below which a wheel stands still (no load but the gearbox)."""
        usable = self.supply_voltage - self.driver_drop
        start = self.motor_resistance * self.friction_torque / self.motor_constant
        return math.inf if usable <= 0 else 255.0 * start / usable


class DcMotor:
    """One L298N channel and its motor: ``torque(duty, direction, speed)``."""

    def __init__(self, cfg, gain=1.0):
        self.cfg = cfg
        self.gain = gain  # [-] torque per amp against the nominal motor

    def torque(self, duty, direction, speed):
        """Motor torque at the wheel [N m] for duty 0..255, direction +1 / -1 / 0 (coast) and
        wheel speed [rad/s]. Coasting gives 0: the L298N's outputs float (IN1 == IN2 with EN
        low), the back-EMF drives no current."""
        c = self.cfg
        if direction == 0 or duty <= 0:
            return 0.0
        volts = (c.supply_voltage - c.driver_drop) * min(duty, 255) / 255.0 * direction
        current = (volts - c.motor_constant * speed) / c.motor_resistance
        current = max(-c.current_limit, min(c.current_limit, current))
        return c.motor_constant * current * self.gain


class SlotEncoder:
    """An LM393 slot sensor on a disc of ``slots`` slots: its output level is the parity of the
    slot index under it, so it has 2 * slots edges per revolution. A missed slot (probability
    ``miss``, drawn once per slot index) shows the level of the slot before: an isolated miss
    loses 2 edges, and a fraction 1 - 2 miss (1 - miss) of the edges remains."""

    def __init__(self, slots, miss=0.0, seed=0, wheel=0):
        self.slots = slots
        self.miss = miss
        self.seed = (seed, wheel)
        self._angle = None   # [rad] at the last update
        self._index = None   # slot index under the sensor then

    def _level(self, index):
        if self.miss > 0.0 and random.Random(hash(self.seed + (index,))).random() < self.miss:
            index -= 1
        return index & 1

    def edges(self, angle, cycle0, cycle1):
        """Wheel at ``angle`` [rad] at ``cycle1``, after the last call's angle at ``cycle0``:
        returns the cycles of the output's level changes in between (the angle taken as linear
        in time over the step)."""
        index = math.floor(angle * self.slots / math.pi)
        out = []
        if self._angle is not None and index != self._index:
            step = 1 if index > self._index else -1
            level = self._level(self._index)
            for boundary in range(self._index + (step > 0), index + (step > 0), step):
                crossed = boundary if step > 0 else boundary - 1
                new = self._level(crossed)
                if new != level:
                    frac = (boundary * math.pi / self.slots - self._angle) / (angle - self._angle)
                    out.append(cycle0 + int(round(min(1.0, max(0.0, frac)) * (cycle1 - cycle0))))
                    level = new
        self._angle, self._index = angle, index
        return out


class SerialLine:
    """The firmware's end of the serial line as a pty whose slave the host opens under
    ``link_path`` (a symlink, as the device node of a USB adapter). Raw: 0xFF and newlines pass."""

    def __init__(self, link_path):
        self.link_path = str(link_path)
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        os.set_blocking(self.master, False)
        tmp = self.link_path + ".new"
        if os.path.lexists(tmp):
            os.remove(tmp)
        os.symlink(os.ttyname(self.slave), tmp)
        os.replace(tmp, self.link_path)

    def write(self, data):
        """Bytes from the firmware to the host; what the pty cannot take is dropped (a host
        that does not read, as a real UART overruns), returns the count dropped."""
        sent = 0
        while sent < len(data):
            try:
                sent += os.write(self.master, data[sent:])
            except BlockingIOError:
                break
        return len(data) - sent

    def read(self, timeout=0.0):
        """Bytes from the host, waiting at most ``timeout`` [s] of wall clock for the first."""
        ready, _, _ = select.select([self.master], [], [], timeout)
        if not ready:
            return b""
        try:
            return os.read(self.master, 4096)
        except (BlockingIOError, OSError):
            return b""

    def close(self):
        try:
            if os.path.islink(self.link_path):
                os.remove(self.link_path)
        finally:
            for fd in (self.master, self.slave):
                try:
                    os.close(fd)
                except OSError:
                    pass


class Harness:
    """The base_cosim process: the MCU, stepped by line commands (firmware/sim/base_cosim.c)."""

    def __init__(self, harness_path, elf_path):
        for what, path in (("firmware_harness", harness_path), ("firmware_elf", elf_path)):
            if not os.path.isfile(path):
                raise ConfigError("parameter %s=%r is not a file (make -C firmware; make -C "
                                  "firmware/sim)" % (what, path))
        # a session of its own: a Ctrl-C to the launch's process group must not kill the MCU
        # under the bridge; it ends with the bridge (QUIT, or EOF on its stdin)
        self.proc = subprocess.Popen([harness_path, elf_path], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, bufsize=1,
                                     start_new_session=True)
        line = self.proc.stdout.readline()
        if not line.startswith("COSIM"):
            self.close()
            raise RuntimeError("base_cosim did not start: %r" % line)
        self.cycle = 0

    def rx(self, data):
        if data:
            self.proc.stdin.write("RX %s\n" % data.hex())

    def step(self, cycle, adc_mv, edges_left, edges_right):
        """Run the MCU to ``cycle``; returns ((duty, dir) left, (duty, dir) right, tx bytes)."""
        self.proc.stdin.write("STEP %d %d %d %s %d %s\n" % (
            cycle, adc_mv, len(edges_left), " ".join(map(str, edges_left)),
            len(edges_right), " ".join(map(str, edges_right))))
        self.proc.stdin.flush()
        reply = self.proc.stdout.readline().split()
        if len(reply) != 7 or reply[0] != "OUT":
            raise RuntimeError("base_cosim failed: %s" % " ".join(reply))
        self.cycle = int(reply[1])
        tx = b"" if reply[6] == "-" else bytes.fromhex(reply[6])
        return (int(reply[2]), int(reply[3])), (int(reply[4]), int(reply[5])), tx

    def close(self):
        if self.proc.poll() is None:
            try:
                self.proc.stdin.write("QUIT\n")
                self.proc.stdin.flush()
                self.proc.wait(timeout=2.0)
            except (OSError, subprocess.TimeoutExpired, ValueError):
                self.proc.kill()
                self.proc.wait()


@dataclasses.dataclass
class FirmwareStep:
    """One firmware step's result (``FirmwareDrive.update``), its bytes not yet sent."""
    tx: bytes                # the firmware's UART bytes, for the host
    answers: list            # topic ids the host will answer tx's complete frames on
    answers_encoder: bool    # tx holds a wheel_encoder (the host answers with a motor_pwm)
    torques: tuple           # [N m] (left, right) motor torques until the next update


class FirmwareDrive:
    """The chain in lockstep; ``update(t, angles, speeds, battery_voltage)`` then
    ``send(step)`` is the step.

    ``link_path``: where the host's serial_bridge finds the port. ``send`` returns the
    wall-clock waits for the host that ran out (the run then depended on the host's speed).
    ``chain_up``: the host
    answered a wheel_encoder with a motor_pwm (link, odometry and controller all running).
    """

    def __init__(self, cfg, harness_path, elf_path, link_path):
        self.cfg = cfg
        self.motors = (DcMotor(cfg), DcMotor(cfg, cfg.right_motor_gain))
        self.encoders = tuple(SlotEncoder(cfg.encoder_slots, cfg.missed_slot_probability,
                                          cfg.seed, i) for i in (0, 1))
        self.line = SerialLine(link_path)
        try:
            self.harness = Harness(harness_path, elf_path)
        except Exception:
            self.line.close()
            raise
        self.from_device = codec.FrameParser()
        self.from_host = codec.FrameParser()
        self.topics = {}          # device topic name -> id (from its TopicInfo frames)
        self.driver = ((0, 0), (0, 0))  # (duty, direction) per wheel after the last step
        self.chain_up = False
        self.host_seen = False    # any byte from the host yet
        self.last_encoder_time = -1.0  # [s] firmware time of its last wheel_encoder message
        self._pending = b""       # host bytes for the UART at the next step

    def update(self, t, angles, speeds, battery_voltage):
        """Run the firmware to time ``t`` [s] (its clock: seconds since the MCU's reset) with the
        wheels at ``angles`` [rad] and turning at ``speeds`` [rad/s], the battery at
        ``battery_voltage`` [V]. Returns a FirmwareStep: the bytes the firmware sent, which the
        caller hands to ``send`` (after what must precede them on the host's side: the bridge
        publishes the clock, the host stamps what it receives with it), and the motor torques
        to apply until the next update."""
        cycle = int(round(t * F_CPU))
        if cycle < self.harness.cycle - OVERSHOOT:
            raise ValueError("time %r s is before the firmware's %r s" % (t, self.harness.cycle / F_CPU))
        cycle = max(cycle, self.harness.cycle)  # a step ends after its last instruction
        c0 = self.harness.cycle
        edges = [enc.edges(a, c0, cycle) for enc, a in zip(self.encoders, angles)]
        mv = int(round(1000.0 * battery_voltage * self.cfg.battery_divider))
        self.harness.rx(self._pending)
        self._pending = b""
        left, right, tx = self.harness.step(cycle, max(0, min(ADC_MAX_MV, mv)), *edges)
        self.driver = (left, right)
        expect = self._expected_answers(tx)
        answers_encoder = self.topics.get(COMMAND_TOPIC) in expect
        if answers_encoder:
            self.last_encoder_time = cycle / F_CPU
        torques = tuple(m.torque(d[0], d[1], w) for m, d, w in zip(self.motors, self.driver, speeds))
        return FirmwareStep(tx, expect, answers_encoder, torques)

    def send(self, step, reply_timeout=None):
        """The bytes of ``step`` (a FirmwareStep of ``update``) to the host, then wait (wall
        clock, at most ``reply_timeout`` [s], default the configured one) for each answer they
        ask for; the answers reach the UART at the next update. Returns the waits that ran out."""
        self.line.write(step.tx)
        timeout = self.cfg.reply_timeout if reply_timeout is None else reply_timeout
        data, expired = self._collect(step.answers, timeout)
        self._pending += data
        return expired

    def _expected_answers(self, tx):
        """Topic ids the host will answer the device's complete frames in ``tx`` with."""
        expect = []
        for item in self.from_device.feed(tx, 0.0):
            if not isinstance(item, codec.Frame):
                continue
            if item.topic_id in (codec.ID_PUBLISHER, codec.ID_SUBSCRIBER):
                try:
                    info = messages.decode_topic_info(item.payload)
                except messages.DecodeError:
                    continue
                self.topics[info.topic_name] = info.topic_id
            elif item.topic_id == codec.ID_TIME:
                expect.append(codec.ID_TIME)
            elif (item.topic_id == self.topics.get(ENCODER_TOPIC)
                  and COMMAND_TOPIC in self.topics):
                expect.append(self.topics[COMMAND_TOPIC])
        return expect

    def _collect(self, expect, timeout):
        """(host bytes waiting now, waits that ran out); for each id in ``expect`` wait (wall
        clock) until a frame of it came."""
        data = bytearray(self.line.read(0.0))
        got = self._host_frames(data)
        expired = 0
        for topic in expect:
            deadline = time.monotonic() + timeout
            while topic not in got:
                left = deadline - time.monotonic()
                if left <= 0.0:
                    expired += 1
                    break
                chunk = self.line.read(left)
                data += chunk
                got += self._host_frames(chunk)
            if topic in got:
                got.remove(topic)
                if topic == self.topics.get(COMMAND_TOPIC):
                    self.chain_up = True
        return bytes(data), expired

    def poll(self, timeout):
        """Take the host's bytes (waiting at most ``timeout`` [s] of wall clock) for the UART's
        next step, the firmware's clock held."""
        data = self.line.read(timeout)
        self._host_frames(data)
        self._pending += data

    def _host_frames(self, data):
        if data:
            self.host_seen = True
        return [f.topic_id for f in self.from_host.feed(bytes(data), 0.0)
                if isinstance(f, codec.Frame)]

    def close(self):
        self.harness.close()
        self.line.close()
