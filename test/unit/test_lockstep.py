"""autocharge.sim.lockstep.LockstepScheduler, without a master: which physics steps carry
what. Hand-computed at 240 Hz physics, 10 Hz camera, 20 Hz state, 2 Hz battery: a frame every
24 steps, a state update every 12, the battery every 120."""
import pytest

from autocharge.sim.lockstep import LOCKSTEP_START, LockstepScheduler

PHYSICS = 240.0  # [Hz]
DT = 1.0 / PHYSICS
EXACT = 1e-12    # [s] arithmetic only


def scheduler(**kw):
    return LockstepScheduler(DT, 10.0, 20.0, 2.0, **kw)


def run(s, steps, t0=0.0, seen=True, encoders=()):
    """The bridge's calls for ``steps`` steps from t0 [s]: {step: [events]}; ``encoders``:
    steps at which the firmware sends a wheel_encoder."""
    log = {}
    for k in range(steps):
        t = t0 + k * DT  # the world's time, as the bridge sums it (close enough here)
        due, ev = s.due(t), []
        if due.clock:
            ev.append("clock")
        if due.battery:
            ev.append("battery")
        if due.frame:
            waited = s.answer_before_frame()
            if waited is not None:
                ev.append(("await", round(waited, 6)))
            ev.append("frame")
            if s.frame_sent(t, seen):
                ev.append(("await", round(t, 6)))
        if due.update:
            ev.append("held" if s.hold_state() else "state")
        if k in encoders:
            waited = s.encoder_sent()
            if waited is not None:
                ev.append(("await encoder", round(waited, 6)))
        if ev:
            log[k] = ev
    return log


def test_timetable_without_lockstep():
    log = run(scheduler(), 121)
    assert sorted(log) == [0, 12, 24, 36, 48, 60, 72, 84, 96, 108, 120]
    assert log[0] == ["clock", "battery", "frame", "state"]
    assert log[12] == ["clock", "state"]
    assert log[24] == ["clock", "frame", "state"]
    assert log[120] == ["clock", "battery", "frame", "state"]
    assert scheduler().apply_each_step


def test_latency_0_waits_at_each_frame():
    s = scheduler(lockstep=True, latency=0)
    log = run(s, 49)
    assert log[0] == ["clock", "battery", "frame", ("await", 0.0), "state"]
    assert log[12] == ["clock", "state"]
    assert log[24] == ["clock", "frame", ("await", 0.1), "state"]
    assert s.outstanding is None and s.apply_each_step


def test_latency_1_awaits_at_the_next_frame_and_holds_the_state_between():
    s = scheduler(lockstep=True, latency=1)
    log = run(s, 49)
    # the state of the frame's own stamp goes out with it (the bridge publishes it before
    # the frame); the update between two frames is held until the answer is in
    assert log[0] == ["clock", "battery", "frame", "held"]
    assert log[12] == ["clock", "held"]
    assert log[24] == ["clock", ("await", 0.0), "frame", "held"]
    assert log[48] == ["clock", ("await", 0.1), "frame", "held"]
    assert s.outstanding == pytest.approx(0.2, abs=EXACT)
    assert not s.apply_each_step


def test_a_frame_nobody_saw_is_not_waited_for():
    s = scheduler(lockstep=True, latency=1)
    log = run(s, 25, seen=False)
    assert log[24] == ["clock", "frame", "state"]
    assert s.outstanding is None


def test_firmware_awaits_before_the_second_wheel_encoder_and_never_holds():
    s = scheduler(lockstep=True, latency=0, firmware=True)
    # wheel_encoder every 100 ms (24 steps) at steps 5, 29, ...
    log = run(s, 49, encoders=(5, 29, 53))
    assert log[0] == ["clock", "battery", "frame", "state"]
    assert 5 not in log  # the first encoder after the frame: odometry at its stamp
    assert log[12] == ["clock", "state"]
    # the second encoder after the frame at 0 came after the next frame (step 24): that
    # frame's answer was awaited there, the frame of 0.1 s is outstanding at step 29 (its first)
    assert log[24] == ["clock", ("await", 0.0), "frame", "state"]
    assert 29 not in log
    s2 = scheduler(lockstep=True, latency=1, firmware=True)
    log2 = run(s2, 25, encoders=(5, 10))
    assert log2[10] == [("await encoder", 0.0)]
    assert log2[24] == ["clock", "frame", "state"]  # nothing left to await there


def test_start_frame_and_clock():
    s = scheduler(lockstep=True)
    # one camera period before LOCKSTEP_START
    assert s.start_stamp() == pytest.approx(LOCKSTEP_START - 0.1, abs=EXACT)
    assert s.start_clock(0.0) == pytest.approx(0.9, abs=EXACT)
    assert s.start_clock(1.0) == pytest.approx(0.95, abs=EXACT)  # half way after 1 s
    assert s.start_clock(1e9) < LOCKSTEP_START
    slow = LockstepScheduler(DT, 0.5, 20.0, 2.0, lockstep=True)
    assert slow.start_stamp() == pytest.approx(0.5 * LOCKSTEP_START, abs=EXACT)
    s.start_frame_sent(False)
    assert not s.start_seen
    s.start_frame_sent(True)
    s.start_frame_sent(False)
    assert s.start_seen  # later copies are repeats
    s.start(LOCKSTEP_START)
    log = run(s, 13, t0=LOCKSTEP_START)
    assert log[0] == ["clock", "battery", "frame", "held"]
    assert log[12] == ["clock", "held"]
