"""The UNO firmware: it builds within the RAM budget, and on the simavr bench it speaks
rosserial revision 1, drives the modelled motors, counts their encoder edges and stops them
on every fault. No ROS: the host side here is a tiny frame helper and pyserial.

Needs the packages listed in firmware/README.md (gcc-avr, avr-libc, arduino-core-avr,
simavr, libsimavr-dev, libelf-dev, pkg-config). Each bench test runs the firmware for a few
seconds. All durations are simulated time, read from the bench's STATE lines, so a loaded
machine that slows the bench down does not break them.
"""
import math
import os
import queue
import re
import shutil
import signal
import struct
import subprocess
import threading
import time
from pathlib import Path

import pytest
import serial

ROOT = Path(__file__).resolve().parents[2]
FIRMWARE = ROOT / "firmware"
BENCH = FIRMWARE / "sim" / "build" / "base_bench"
HEADER_LINES = 5  # lines the bench's start-up may print before its PTY line
# FIRMWARE_ELF runs the bench tests on another build of the sketch, e.g. against a generated
# stock ros_lib: make -C firmware LIB_DIR=... BUILD=...
ELF = Path(os.environ.get("FIRMWARE_ELF", FIRMWARE / "build" / "autocharge_base.elf"))

VECTOR3_MD5 = "4a842b65f413084dc2b10fb484ea7f17"
FLOAT32_MD5 = "73fcbf46b49191e672908e50842a83d4"
BATTERY_PERIOD = 1.0  # [s] battery_voltage period
BUFFER_SIZE = 128  # [bytes] the firmware's input and output buffers
RAM_LIMIT = 1536  # [bytes] 75% of the UNO's 2048
TICKS_PER_REV = 40  # both edges of a 20-slot disk
ENCODER_PERIOD = 0.1  # [s]
CMD_TIMEOUT = 0.5  # [s]
SYNC_TIMEOUT = 11.0  # [s] unconfigured without a time reply
SYNC_PERIOD = 2.5  # [s] time request period

TOPIC_PUBLISHER, TOPIC_SUBSCRIBER, TOPIC_LOG, TOPIC_TIME = 0, 1, 7, 10
REQUEST_TOPICS = bytes.fromhex("fffe0000ff0000ff")
TX_STOP = bytes.fromhex("fffe0000ff0b00f4")
TIME_REQUEST = bytes.fromhex("fffe0800f70a000000000000000000f5")

STATE_PERIOD = 0.1  # [s] bench STATE line period
RATE_TOL = 0.5  # [Hz]
SPEED_REL_TOL = 0.05  # [-] wheel speed and tick rate against the motor model
TIMING_TOL = 0.15  # [s] STATE grid (0.1 s) plus serial latency


def frame(topic, payload=b""):
    """One rosserial revision 1 frame."""
    n = len(payload)
    lo, hi = n & 0xFF, n >> 8
    tl, th = topic & 0xFF, topic >> 8
    return (bytes([0xFF, 0xFE, lo, hi, 255 - (lo + hi) % 256, tl, th]) + payload
            + bytes([255 - (tl + th + sum(payload)) % 256]))


def vector3(x, y, z=0.0):
    return struct.pack("<ddd", x, y, z)


def ros_string(data, offset):
    n = struct.unpack_from("<I", data, offset)[0]
    return data[offset + 4:offset + 4 + n].decode(), offset + 4 + n


def topic_info(payload):
    topic_id = struct.unpack_from("<H", payload, 0)[0]
    name, off = ros_string(payload, 2)
    msg_type, off = ros_string(payload, off)
    md5, off = ros_string(payload, off)
    buffer_size = struct.unpack_from("<i", payload, off)[0]
    assert off + 4 == len(payload)
    return {"id": topic_id, "name": name, "type": msg_type, "md5": md5, "buffer": buffer_size}


class FrameReader(threading.Thread):
    """Reads the pty, checks every frame, queues (sim time, topic, payload, raw bytes)."""

    def __init__(self, port, clock):
        super().__init__(daemon=True)
        self.port = port
        self.clock = clock
        self.frames = queue.Queue()
        self.bad = 0  # frames with a wrong checksum, or stray bytes between frames
        self.running = True

    def run(self):
        buf = bytearray()
        while self.running:
            try:
                buf += self.port.read(256)
            except (serial.SerialException, OSError, TypeError):
                return
            while True:
                start = buf.find(b"\xff\xfe")
                if start < 0 or len(buf) - start < 8:
                    break
                if start > 0:
                    self.bad += 1
                    del buf[:start]
                lo, hi, lchk = buf[2], buf[3], buf[4]
                n = lo | hi << 8
                if (lo + hi + lchk) % 256 != 255 or n > 1024:
                    self.bad += 1
                    del buf[:2]
                    continue
                if len(buf) < n + 8:
                    break
                raw = bytes(buf[:n + 8])
                del buf[:n + 8]
                if sum(raw[5:]) % 256 != 255:
                    self.bad += 1
                    continue
                self.frames.put((self.clock(), raw[5] | raw[6] << 8, raw[7:-1], raw))


class Bench:
    """The bench process, its STATE lines (the simulated clock) and the firmware's link."""

    def __init__(self, *args):
        self.proc = subprocess.Popen([str(BENCH), *args, str(ELF)], stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True)
        # the BENCH header, then the PTY line; by prefix, as chain_harness reads them (beside
        # stress-ng the PTY line once came first, with no header before it)
        self.header, seen = None, []
        for _ in range(HEADER_LINES):
            line = self.proc.stdout.readline()
            seen.append(line)
            if line.startswith("BENCH"):
                self.header = line
            elif line.startswith("PTY /dev/") or not line:
                break
        assert line.startswith("PTY /dev/"), seen
        self.states = []  # STATE dicts, t [s] simulated
        self.last_host = time.monotonic()  # [s] host time of the last STATE line
        self.done = None
        self.lock = threading.Lock()
        self.stdout_thread = threading.Thread(target=self._read_stdout, daemon=True)
        self.stdout_thread.start()
        self.port = serial.Serial(line.split()[1], 57600, timeout=0.02)
        self.reader = FrameReader(self.port, self.now)
        self.reader.start()

    def _read_stdout(self):
        for line in self.proc.stdout:
            if line.startswith("STATE"):
                state = {k: float(v) for k, v in (kv.split("=") for kv in line.split()[1:])}
                with self.lock:
                    self.states.append(state)
                    self.last_host = time.monotonic()
            elif line.startswith("DONE"):
                self.done = line

    def now(self):
        """Simulated time [s]: the last STATE line plus the host time since, at most 0.1 s."""
        with self.lock:
            t = self.states[-1]["t"] if self.states else 0.0
            return t + min(time.monotonic() - self.last_host, STATE_PERIOD)

    def state(self):
        with self.lock:
            return dict(self.states[-1])

    def states_between(self, t0, t1=math.inf):
        with self.lock:
            return [s for s in self.states if t0 <= s["t"] <= t1]

    def send(self, data):
        self.port.write(data)

    def pwm(self, left, right):
        self.send(frame(self.sub_id, vector3(left, right)))

    def next_frame(self, topic=None, timeout=2.0):
        """Next frame (on `topic` if given; others are skipped); timeout in host seconds."""
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError("no frame on topic %s within %.1f s" % (topic, timeout))
            try:
                item = self.reader.frames.get(timeout=left)
            except queue.Empty:
                continue
            if topic is None or item[1] == topic:
                return item

    def run(self, duration, pwm=None):
        """Frames of the next `duration` simulated seconds; sends motor_pwm every 0.1 s if
        pwm is given."""
        frames = []
        end = self.now() + duration
        next_cmd = self.now()
        host_deadline = time.monotonic() + 20 * duration + 5  # a bench that stopped
        while self.now() < end:
            assert time.monotonic() < host_deadline, "bench does not advance"
            if pwm is not None and self.now() >= next_cmd:
                self.pwm(*pwm)
                next_cmd += 0.1
            try:
                frames.append(self.reader.frames.get(timeout=0.005))
            except queue.Empty:
                pass
        return frames

    def handshake(self):
        """Request topics, check the answer, reply to the time request; returns TopicInfos."""
        while not self.reader.frames.empty():  # what came before is not the answer
            self.reader.frames.get()
        self.send(REQUEST_TOPICS)
        raw = self.next_frame()[3]
        assert raw == TIME_REQUEST, raw.hex()
        # the publishers' TopicInfos, then the subscriber's
        pubs = []
        while True:
            _, topic, payload, _ = self.next_frame()
            if topic == TOPIC_PUBLISHER:
                pubs.append(topic_info(payload))
            elif topic == TOPIC_SUBSCRIBER:
                break
        infos = [pubs[0], topic_info(payload)]
        self.publishers = pubs
        self.reply_time()
        self.pub_id = infos[0]["id"]
        self.sub_id = infos[1]["id"]
        self.t_sync = self.now()
        return infos

    def reply_time(self, t=1700000000.25):
        self.send(frame(TOPIC_TIME, struct.pack("<II", int(t), int((t % 1) * 1e9))))

    def stop(self):
        self.reader.running = False
        self.proc.send_signal(signal.SIGTERM)
        code = self.proc.wait(timeout=5)
        self.stdout_thread.join(timeout=5)  # it ends at the DONE line and EOF
        self.port.close()
        return code


def ticks(frames, pub_id):
    out = []
    for t, topic, payload, _ in frames:
        if topic == pub_id:
            assert len(payload) == 24
            out.append((t,) + struct.unpack("<ddd", payload))
    return out


def logs(frames):
    return [(p[0], p[5:].decode()) for _, topic, p, _ in frames if topic == TOPIC_LOG]


def expected_speed(pwm, supply=4.8, drop=2.0, k=0.2, resistance=7.5, friction=0.057):
    """Steady wheel speed of the bench's motor model [rad/s] (firmware/README.md)."""
    v = (supply - drop) * abs(pwm) / 255.0
    vs = resistance * friction / k
    return math.copysign(max(0.0, v - vs) / k, pwm)


@pytest.fixture(scope="module")
def built():
    missing = [tool for tool in ("avr-gcc", "pkg-config") if not shutil.which(tool)]
    assert not missing, "install the firmware packages (firmware/README.md): %s" % missing
    out = subprocess.run(["make", "-C", str(FIRMWARE)], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    sim = subprocess.run(["make", "-C", str(FIRMWARE / "sim")], capture_output=True, text=True)
    assert sim.returncode == 0, sim.stdout + sim.stderr
    return out.stdout


@pytest.fixture
def bench(built, request):
    b = Bench(*getattr(request, "param", ()))
    yield b
    assert b.stop() == 0
    assert b.done and b.done.startswith("DONE")
    assert b.reader.bad == 0, "frames with bad checksums or stray bytes"


# --- build ---------------------------------------------------------------------------------

def test_build_fits_ram_budget(built):
    m = re.search(r"flash: (\d+) bytes of 32256; RAM: (\d+) bytes", built)
    assert m, built
    flash, ram = int(m.group(1)), int(m.group(2))
    assert flash < 32256
    assert ram <= RAM_LIMIT


def test_build_fails_above_ram_limit(built):
    out = subprocess.run(["make", "-C", str(FIRMWARE), "size", "RAM_LIMIT=500"],
                         capture_output=True, text=True)
    assert out.returncode != 0
    assert "static RAM use" in out.stdout


# --- float64 codec (host build of the library's msg.h) ---------------------------------------

@pytest.fixture(scope="module")
def codec(tmp_path_factory):
    exe = tmp_path_factory.mktemp("codec") / "float64_codec"
    subprocess.run(["g++", "-std=c++11", "-Wall", "-Wextra", "-Werror", "-I",
                    str(FIRMWARE / "lib" / "ros_lib"), "-o", str(exe),
                    str(FIRMWARE / "test" / "float64_codec.cpp")], check=True)

    def run(lines):
        out = subprocess.run([str(exe)], input="\n".join(lines) + "\n", capture_output=True,
                             text=True, check=True).stdout.split()
        assert len(out) == len(lines)
        return [int(x, 16) for x in out]
    return run


def f32_bits(x):
    return struct.unpack("<I", struct.pack("<f", x))[0]


def f64_bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


FLOAT32_CASES = [0.0, -0.0, 1.0, -1.0, 0.1, 255.0, -255.0, 123.456, 3.4028234663852886e38,
                 1.1754943508222875e-38,  # smallest normal
                 1.401298464324817e-45, 5.877471754111438e-39,  # subnormals
                 math.inf, -math.inf]


def test_float64_encoding_is_the_exact_double_of_the_float(codec):
    values = [struct.unpack("<f", struct.pack("<f", v))[0] for v in FLOAT32_CASES]
    got = codec(["e %08x" % f32_bits(v) for v in values])
    assert got == [f64_bits(v) for v in values]
    nan = codec(["e 7fc00000"])[0]
    assert math.isnan(struct.unpack("<d", struct.pack("<Q", nan))[0])


def test_float64_decoding_rounds_to_the_nearest_float(codec):
    doubles = [0.0, -0.0, 1.0, 0.1, -230.6, 1e30, -1e-30, 255.00000001, math.inf, -math.inf]
    got = codec(["d %016x" % f64_bits(v) for v in doubles])
    assert got == [f32_bits(v) for v in doubles]
    # beyond the float range: inf, below it: zero; NaN stays NaN
    got = codec(["d %016x" % f64_bits(v) for v in (1e300, -1e300, 1e-300)] + ["d 7ff8000000000000"])
    assert got[:3] == [f32_bits(math.inf), f32_bits(-math.inf), f32_bits(0.0)]
    assert math.isnan(struct.unpack("<f", struct.pack("<I", got[3]))[0])


# --- link ----------------------------------------------------------------------------------

def test_handshake_topics_and_rates(bench):
    pub, sub = bench.handshake()
    assert pub == {"id": pub["id"], "name": "wheel_encoder", "type": "geometry_msgs/Vector3",
                   "md5": VECTOR3_MD5, "buffer": BUFFER_SIZE}
    assert sub == {"id": sub["id"], "name": "motor_pwm", "type": "geometry_msgs/Vector3",
                   "md5": VECTOR3_MD5, "buffer": BUFFER_SIZE}
    assert pub["id"] >= 100 and sub["id"] >= 100 and pub["id"] != sub["id"]
    battery = bench.publishers[1]
    assert battery == {"id": battery["id"], "name": "battery_voltage", "type": "std_msgs/Float32",
                       "md5": FLOAT32_MD5, "buffer": BUFFER_SIZE}
    assert len(bench.publishers) == 2 and battery["id"] not in (pub["id"], sub["id"])

    frames = bench.run(5.5)
    level, text = logs(frames)[0]
    assert level == 1 and "autocharge_base" in text  # INFO start message

    enc = ticks(frames, pub["id"])
    rate = (len(enc) - 1) / (enc[-1][0] - enc[0][0])
    assert abs(rate - 1 / ENCODER_PERIOD) < RATE_TOL
    for _, x, y, z in enc:
        assert x == 0 and y == 0 and z == 0  # motors off at boot

    volts = [(t, p) for t, topic, p, _ in frames if topic == battery["id"]]
    assert all(len(p) == 4 for _, p in volts)  # float32 [V]; the bench leaves A0 at 0 V
    assert len(volts) >= 4
    period = (volts[-1][0] - volts[0][0]) / (len(volts) - 1)
    assert period == pytest.approx(BATTERY_PERIOD, abs=TIMING_TOL)

    requests = [t for t, topic, _, raw in frames if raw == TIME_REQUEST]
    assert len(requests) == len([f for f in frames if f[1] == TOPIC_TIME]) == 2
    assert requests[0] - bench.t_sync == pytest.approx(SYNC_PERIOD, abs=TIMING_TOL)
    assert requests[1] - requests[0] == pytest.approx(SYNC_PERIOD, abs=TIMING_TOL)


# --- motors and encoders -------------------------------------------------------------------

@pytest.mark.parametrize("bench", [("--supply", "7.4")], indirect=True)
def test_ticks_follow_the_modelled_speed(bench):
    bench.handshake()
    left_pwm, right_pwm = 230, -200
    spin_up = bench.run(1.0, pwm=(left_pwm, right_pwm))  # 6 time constants
    steady = bench.run(3.0, pwm=(left_pwm, right_pwm))
    s = bench.state()
    assert s["duty_l"] == left_pwm and s["dir_l"] == 1
    assert s["duty_r"] == -right_pwm and s["dir_r"] == -1
    w_left = expected_speed(left_pwm, supply=7.4)
    w_right = expected_speed(right_pwm, supply=7.4)
    assert s["w_l"] == pytest.approx(w_left, rel=SPEED_REL_TOL)
    assert s["w_r"] == pytest.approx(w_right, rel=SPEED_REL_TOL)

    # firmware ticks per second (on its own 100 ms clock) against the modelled wheel speed
    enc = ticks(steady, bench.pub_id)
    assert len(enc) >= 28
    for _, x, y, z in enc:
        assert x > 0 and y < 0 and z == 0  # ticks carry the driven direction
        assert x == int(x) and struct.unpack("<f", struct.pack("<f", x))[0] == x
    span = len(enc) * ENCODER_PERIOD
    rate_l = sum(e[1] for e in enc) / span
    rate_r = sum(e[2] for e in enc) / span
    assert rate_l == pytest.approx(w_left * TICKS_PER_REV / (2 * math.pi), rel=SPEED_REL_TOL)
    assert rate_r == pytest.approx(w_right * TICKS_PER_REV / (2 * math.pi), rel=SPEED_REL_TOL)

    # once the wheels have coasted to rest, every edge the bench made was reported once
    rest = bench.run(2.0)
    s = bench.state()
    assert s["duty_l"] == 0 and s["w_l"] == pytest.approx(0, abs=0.01)
    total = ticks(spin_up + steady + rest, bench.pub_id)
    assert sum(e[1] for e in total) == s["edges_l"]
    assert -sum(e[2] for e in total) == s["edges_r"]


def test_dead_band_at_the_thesis_supply(bench):
    bench.handshake()
    bench.run(1.5, pwm=(180, 180))  # below the dead band (195 of 255)
    s = bench.state()
    assert s["duty_l"] == 180 and s["w_l"] == 0 and s["w_r"] == 0 and s["edges_l"] == 0
    frames = bench.run(1.5, pwm=(255, 255))
    s = bench.state()
    assert s["w_l"] == pytest.approx(expected_speed(255), rel=SPEED_REL_TOL)
    assert sum(e[1] for e in ticks(frames, bench.pub_id)) > 0


def test_motors_stop_500ms_after_last_command(bench):
    bench.handshake()
    bench.run(1.0, pwm=(220, 220))
    bench.pwm(220, 220)
    t_last = bench.now()
    frames = bench.run(1.2)
    states = bench.states_between(t_last)
    stopped = [s["t"] - t_last for s in states if s["duty_l"] == 0 and s["duty_r"] == 0]
    running = [s["t"] - t_last for s in states if s["duty_l"] == 220]
    assert stopped, states
    # the first STATE line after the stop is at most one STATE period late
    assert CMD_TIMEOUT - TIMING_TOL <= stopped[0] <= CMD_TIMEOUT + STATE_PERIOD + TIMING_TOL
    assert max(running) >= CMD_TIMEOUT - STATE_PERIOD - TIMING_TOL
    assert all(s["duty_l"] == 0 for s in states if s["t"] - t_last > stopped[0])
    assert any(level == 2 and "motor_pwm" in text for level, text in logs(frames))


# --- faults --------------------------------------------------------------------------------

def test_tx_stop_stops_motors_and_link(bench):
    bench.handshake()
    bench.run(0.6, pwm=(240, 240))
    assert bench.state()["duty_l"] == 240
    bench.send(TX_STOP)
    t_stop = bench.now()
    frames = bench.run(1.0, pwm=(240, 240))  # commands now fall on a closed link
    assert all(s["duty_l"] == 0 for s in bench.states_between(t_stop + TIMING_TOL))
    assert [f for f in frames if f[1] == bench.pub_id and f[0] > t_stop + TIMING_TOL] == []
    # and the link comes back on the next topic request
    bench.handshake()
    bench.run(0.6, pwm=(240, 240))
    assert bench.state()["duty_l"] == 240


def test_bad_frames_are_dropped(bench):
    bench.handshake()
    sub = bench.sub_id
    bench.pwm(230, 230)
    bench.run(0.3)
    assert bench.state()["duty_l"] == 230

    # an over-long frame, a wrong length, a bad checksum: none may change the command
    bench.send(frame(sub, bytes(range(256)) * 2))  # would overwrite the handle's tables
    bench.send(frame(sub, vector3(10, 10)[:16]))
    bad = bytearray(frame(sub, vector3(100, 100)))
    bad[-1] ^= 0x55
    bench.send(bytes(bad))
    # a stray 0xff before a good frame must not eat its header; 210.4 rounds to 210
    bench.send(b"\xff" + frame(sub, vector3(210.4, -240.6)))
    bench.run(0.3)
    s = bench.state()
    assert (s["duty_l"], s["dir_l"], s["duty_r"], s["dir_r"]) == (210, 1, 241, -1)

    # out of range is clamped, NaN and inf stop the motors with a warning
    bench.pwm(1000, -1000)
    bench.run(0.3)
    s = bench.state()
    assert (s["duty_l"], s["duty_r"], s["dir_r"]) == (255, 255, -1)
    bench.pwm(float("nan"), 100)
    frames = bench.run(0.3)
    s = bench.state()
    assert s["duty_l"] == 0 and s["duty_r"] == 0
    assert any(level == 2 and "finite" in text for level, text in logs(frames))
    bench.pwm(200, 200)
    bench.run(0.3)
    assert bench.state()["duty_l"] == 200
    bench.pwm(100, float("inf"))
    bench.run(0.3)
    assert bench.state()["duty_l"] == 0
    # still alive
    bench.pwm(200, 200)
    bench.run(0.3)
    assert bench.state()["duty_l"] == 200


def test_lost_sync_stops_motors(bench):
    """No time reply for 11 s: the device drops the link and the motors."""
    bench.handshake()
    frames = bench.run(SYNC_TIMEOUT + 1.0, pwm=(230, 230))  # time requests unanswered
    last_enc = max(t for t, topic, _, _ in frames if topic == bench.pub_id)
    assert last_enc - bench.t_sync == pytest.approx(SYNC_TIMEOUT, abs=TIMING_TOL + 0.1)
    t_lost = bench.t_sync + SYNC_TIMEOUT
    assert all(s["duty_l"] == 230 for s in bench.states_between(t_lost - 1.0, t_lost - 0.3))
    after = bench.states_between(t_lost + TIMING_TOL + 0.1)
    assert after and all(s["duty_l"] == 0 for s in after)
