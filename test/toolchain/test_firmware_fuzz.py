"""Sanitizer fuzz test of the UNO firmware: the unchanged sketch and its rosserial client library
built for the host with AddressSanitizer and UndefinedBehaviorSanitizer (firmware/test/host/),
driven by a seeded fuzz driver that plays the host end of the 57600 baud line on a simulated
clock: valid traffic (topic negotiation, time replies, motor_pwm) interleaved with malformed
frames (declared lengths up to 0xFFFF, bad checksums, stray 0xFF, truncations, every topic id,
NaN/inf/huge commands) and time gaps. The driver checks the motor safety rules of
firmware/README.md after every loop() and that a valid frame after garbage is accepted within
one frame; it prints one summary line and exits 1 on a broken rule, a sanitizer report aborts.

No ROS, no AVR tools: g++ with libasan and libubsan. About 15 s, mostly the build.
"""
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HOST = ROOT / "firmware" / "test" / "host"
SKETCH = ROOT / "firmware" / "autocharge_base" / "autocharge_base.ino"

SEED = 1             # the driver's random sequence is the same on every machine
FRAMES = 50000       # host frames; about 6 h of simulated link time, ~1 s of CPU
RUN_TIMEOUT = 60     # [s] wall clock, generous for a loaded machine
BUILD_TIMEOUT = 300  # [s]


def build(out_dir, extra=()):
    assert shutil.which("g++"), "install g++ (the Makefile's apt list has it)"
    res = subprocess.run(["make", "-s", "-C", str(HOST), "BUILD=%s" % out_dir, *extra],
                         capture_output=True, text=True, timeout=BUILD_TIMEOUT)
    assert res.returncode == 0, res.stdout + res.stderr
    return out_dir / "fuzz_driver"


def run(exe, seed=SEED, frames=FRAMES):
    res = subprocess.run([str(exe), str(seed), str(frames)], capture_output=True, text=True,
                         timeout=RUN_TIMEOUT)
    summary = [line for line in res.stdout.splitlines() if line.startswith("fuzz: ")]
    return res, summary[-1] if summary else ""


def field(summary, name):
    m = re.search(r"\b%s=(\S+)" % name, summary)
    assert m, (name, summary)
    return m.group(1)


@pytest.fixture(scope="module")
def driver(tmp_path_factory):
    return build(tmp_path_factory.mktemp("fuzz"))


def test_fuzz_keeps_every_safety_rule(driver):
    res, summary = run(driver)
    assert "Sanitizer" not in res.stderr and "runtime error" not in res.stderr, res.stderr[-4000:]
    assert res.returncode == 0, (res.stdout[-4000:], res.stderr[-4000:])
    assert field(summary, "violations") == "0", summary
    assert int(field(summary, "frames")) >= FRAMES
    # the run exercised what it claims: commands applied and refused, the link dropped by
    # TX_STOP and by the sync timeout, non-finite stops, resyncs after malformed input
    for name in ("commands_applied", "ignored_while_down", "tx_stops", "sync_timeouts",
                 "nonfinite_stops", "resync_checked", "negotiations", "battery_frames"):
        assert int(field(summary, name)) > 0, (name, summary)


def test_declared_lengths_the_buffer_cannot_hold_cost_no_frame(driver):
    """Each over-long length (the 16-bit edge cases too) is followed at once by valid frames:
    the first one is accepted, 0 bytes lost (before the fix: 160 bytes for 0x81, 32784 for
    0x8000, none within 15 s for 0xfffd, and 0xfffe/0xffff only by the skip counter's wrap)."""
    _, summary = run(driver, frames=0)
    lost = dict(re.findall(r"len=(0x[0-9a-f]{4}):(\S+)", summary))
    assert set(lost) == {"0x0081", "0x00c8", "0x8000", "0xfffd", "0xfffe", "0xffff"}, summary
    assert set(lost.values()) == {"0"}, summary


def test_fuzz_finds_a_late_command_timeout(driver, tmp_path):
    """The driver can fail: the sketch with a 600 ms command timeout breaks the 500 ms rule."""
    src = SKETCH.read_text()
    assert "CMD_TIMEOUT_MS = 500;" in src
    mutant = tmp_path / "autocharge_base.ino"
    mutant.write_text(src.replace("CMD_TIMEOUT_MS = 500;", "CMD_TIMEOUT_MS = 600;"))
    # the driver's build with its times kept: only the sketch's object is rebuilt
    shutil.copytree(driver.parent, tmp_path / "build")
    exe = build(tmp_path / "build", ["SKETCH_INO=%s" % mutant])
    res, summary = run(exe, frames=5000)
    assert res.returncode == 1, summary
    assert int(field(summary, "timeout")) > 0, summary
