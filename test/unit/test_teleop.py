"""KeyTeleop: teleop_twist_keyboard's key map and speed state, no terminal (thesis 4.3)."""
import math

import pytest

from autocharge.config import ConfigError
from autocharge.base.teleop import (CTRL_C, MOVE_BINDINGS, NO_KEY, SPEED_BINDINGS, KeyTeleop,
                               TeleopConfig, help_text)

SPEED_TOL = 1e-9  # [m/s] / [rad/s]: the values are products of a few decimal factors

SPEED, TURN = 0.2, 0.7  # [m/s], [rad/s] the thesis defaults


def make(**kw):
    return KeyTeleop(TeleopConfig(**kw))


def assert_cmd(cmd, expected):
    assert len(cmd) == 4
    for got, want in zip(cmd, expected):
        assert got == pytest.approx(want, abs=SPEED_TOL), (cmd, expected)


def test_defaults_are_the_thesis_values():
    cfg = TeleopConfig()
    assert (cfg.speed, cfg.turn, cfg.repeat_rate, cfg.key_timeout) == (0.2, 0.7, 0.0, 0.0)
    assert cfg.holonomic is False


# (key, vx [m/s], wz [rad/s]) at speed 0.2 / turn 0.7, teleop_twist_keyboard's table.
PLANAR_KEYS = [
    ("i", SPEED, 0.0), ("o", SPEED, -TURN), ("j", 0.0, TURN), ("l", 0.0, -TURN),
    ("u", SPEED, TURN), (",", -SPEED, 0.0), (".", -SPEED, TURN), ("m", -SPEED, -TURN),
    ("I", SPEED, 0.0), ("<", -SPEED, 0.0),
]


@pytest.mark.parametrize("key,vx,wz", PLANAR_KEYS)
def test_move_keys(key, vx, wz):
    assert_cmd(make().update(key, 0.0), (vx, 0.0, 0.0, wz))


# Shift keys: (key, vx [m/s], vy [m/s]) in holonomic mode.
SHIFT_KEYS = [("U", SPEED, SPEED), ("O", SPEED, -SPEED), ("J", 0.0, SPEED), ("L", 0.0, -SPEED),
              ("M", -SPEED, SPEED), (">", -SPEED, -SPEED)]


@pytest.mark.parametrize("key,vx,vy", SHIFT_KEYS)
def test_shift_keys_strafe_only_when_holonomic(key, vx, vy):
    assert_cmd(make(holonomic=True).update(key, 0.0), (vx, vy, 0.0, 0.0))
    # diff-drive: the y part is dropped, x stays
    assert_cmd(make().update(key, 0.0), (vx, 0.0, 0.0, 0.0))


def test_t_and_b_move_along_z():
    tele = make()
    assert_cmd(tele.update("t", 0.0), (0.0, 0.0, SPEED, 0.0))
    assert_cmd(tele.update("b", 0.1), (0.0, 0.0, -SPEED, 0.0))


def test_every_binding_is_covered():
    assert set(MOVE_BINDINGS) == set("uiojlm,.UIOJLM<>tb")
    assert set(SPEED_BINDINGS) == set("qzwxec")


def test_speed_keys_scale_by_ten_percent_and_keep_the_direction():
    tele = make()
    tele.update("u", 0.0)                           # forward + left
    assert_cmd(tele.update("q", 0.1), (0.22, 0.0, 0.0, 0.77))
    assert_cmd(tele.update("w", 0.2), (0.242, 0.0, 0.0, 0.77))
    assert_cmd(tele.update("e", 0.3), (0.242, 0.0, 0.0, 0.847))
    assert_cmd(tele.update("x", 0.4), (0.2178, 0.0, 0.0, 0.847))
    assert_cmd(tele.update("c", 0.5), (0.2178, 0.0, 0.0, 0.7623))
    assert_cmd(tele.update("z", 0.6), (0.19602, 0.0, 0.0, 0.68607))
    assert tele.speed == pytest.approx(0.19602, abs=SPEED_TOL)
    assert tele.turn == pytest.approx(0.68607, abs=SPEED_TOL)


@pytest.mark.parametrize("key", ["k", "K", "a", " ", "\x1b", "1", "\r"])
def test_anything_else_stops(key):
    tele = make()
    tele.update("i", 0.0)
    assert_cmd(tele.update(key, 0.1), (0.0, 0.0, 0.0, 0.0))
    assert not tele.quit
    # the speeds are kept: the next move key goes at the same speed
    assert_cmd(tele.update("i", 0.2), (SPEED, 0.0, 0.0, 0.0))


def test_ctrl_c_stops_and_quits():
    tele = make()
    tele.update("i", 0.0)
    assert_cmd(tele.update(CTRL_C, 0.1), (0.0, 0.0, 0.0, 0.0))
    assert tele.quit


def test_limits_clamp_start_values_and_scaling():
    tele = make(speed=0.5, turn=0.7, max_speed=0.3, max_turn=0.75)
    assert tele.speed == pytest.approx(0.3, abs=SPEED_TOL)   # ~speed above max_speed
    tele.update("u", 0.0)
    assert_cmd(tele.update("q", 0.1), (0.3, 0.0, 0.0, 0.75))  # 0.77 clamped to 0.75
    assert "limit" in tele.status()
    assert_cmd(tele.update("z", 0.2), (0.27, 0.0, 0.0, 0.675))


def test_no_limit_when_zero():
    tele = make()
    tele.update("i", 0.0)
    for _ in range(10):
        tele.update("w", 0.1)
    assert tele.speed == pytest.approx(SPEED * 1.1 ** 10, abs=SPEED_TOL)


def test_no_key_without_timeout_keeps_moving():
    tele = make()
    tele.update("i", 0.0)
    assert_cmd(tele.update(NO_KEY, 1000.0), (SPEED, 0.0, 0.0, 0.0))


def test_key_timeout_stops_after_the_last_key():
    tele = make(key_timeout=0.5)
    assert_cmd(tele.update(NO_KEY, 0.0), (0.0, 0.0, 0.0, 0.0))  # nothing pressed yet
    tele.update("i", 1.0)
    assert_cmd(tele.update(NO_KEY, 1.4), (SPEED, 0.0, 0.0, 0.0))
    tele.update("q", 1.25)                                       # any key restarts the clock
    assert_cmd(tele.update(NO_KEY, 1.7), (0.22, 0.0, 0.0, 0.0))
    assert_cmd(tele.update(NO_KEY, 1.75), (0.0, 0.0, 0.0, 0.0))  # 0.5 s after the 'q'
    assert_cmd(tele.update(NO_KEY, 2.5), (0.0, 0.0, 0.0, 0.0))
    assert tele.speed == pytest.approx(0.22, abs=SPEED_TOL)     # speeds survive the stop


@pytest.mark.parametrize("key", [None, b"i", "ij", 3])
def test_bad_key_is_an_error(key):
    with pytest.raises(ValueError):
        make().update(key, 0.0)


@pytest.mark.parametrize("t", [math.nan, math.inf])
def test_non_finite_time_is_an_error(t):
    with pytest.raises(ValueError):
        make().update("i", t)


@pytest.mark.parametrize("kw", [dict(speed=0.0), dict(turn=-1.0), dict(speed=math.nan),
                                dict(max_speed=-0.1), dict(repeat_rate=-1.0),
                                dict(key_timeout=math.inf), dict(holonomic="yes")])
def test_bad_config_is_rejected(kw):
    with pytest.raises(ConfigError):
        TeleopConfig(**kw)


def test_help_text_shows_the_key_map_and_the_notes():
    text = help_text(TeleopConfig(key_timeout=0.5))
    for line in ("u    i    o", "j    k    l", "m    ,    .", "U    I    O", "M    <    >",
                 "t : up (+z)", "q/z", "w/x", "e/c", "CTRL-C to quit", "diff-drive", "0.5 s"):
        assert line in text
    assert "diff-drive" not in help_text(TeleopConfig(holonomic=True))
    assert make().status() == "currently:\tspeed 0.2\tturn 0.7"
