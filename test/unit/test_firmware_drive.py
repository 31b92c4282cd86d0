"""autocharge.sim.firmware_drive's models: motor torque, dead band, encoder edges (no simavr)."""
import math

import pytest

from autocharge.config import ConfigError
from autocharge.sim.firmware_drive import DcMotor, DriveChainConfig, SlotEncoder

TORQUE_TOL = 1e-12   # [N m] exact arithmetic
PWM_TOL = 0.01       # [PWM]


def test_dead_band_of_the_thesis_supply_and_of_7v4():
    # 255 * R * f / k / (supply - drop) = 255 * 7.5 * 0.057 / 0.2 / 2.8 = 194.67 at 4.8 V
    assert DriveChainConfig().deadband_pwm == pytest.approx(194.665, abs=PWM_TOL)
    # and / 5.4 = 100.94 at 7.4 V
    assert DriveChainConfig(supply_voltage=7.4).deadband_pwm == pytest.approx(100.94, abs=PWM_TOL)
    assert DriveChainConfig(supply_voltage=1.5).deadband_pwm == math.inf


def test_motor_torque_by_hand():
    m = DcMotor(DriveChainConfig(supply_voltage=7.4))
    # duty 255 forward, standing: V = 5.4 V, I = 5.4 / 7.5 = 0.72 A, torque 0.144 N m
    assert m.torque(255, 1, 0.0) == pytest.approx(0.144, abs=TORQUE_TOL)
    # duty 127.5 / 255 backward at -5 rad/s: V = -2.7, back-EMF -1.0, I = -1.7 / 7.5
    assert m.torque(127.5, -1, -5.0) == pytest.approx(0.2 * -1.7 / 7.5, abs=TORQUE_TOL)
    # coasting (IN1 == IN2) or duty 0: no torque, even while the wheel turns
    assert m.torque(200, 0, 3.0) == 0.0
    assert m.torque(0, 1, 3.0) == 0.0
    # the back-EMF brakes above the no-load speed 5.4 / 0.2 = 27 rad/s
    assert m.torque(255, 1, 30.0) == pytest.approx(0.2 * (5.4 - 6.0) / 7.5, abs=TORQUE_TOL)


def test_current_limit_and_unequal_motor():
    cfg = DriveChainConfig(supply_voltage=24.0, current_limit=1.0)
    # 22 V / 7.5 ohm = 2.9 A, limited to 1 A: 0.2 N m; the right motor gives 0.9 of it
    assert DcMotor(cfg).torque(255, 1, 0.0) == pytest.approx(0.2, abs=TORQUE_TOL)
    assert DcMotor(cfg, 0.9).torque(255, 1, 0.0) == pytest.approx(0.18, abs=TORQUE_TOL)


def test_encoder_edges_at_the_slot_boundaries():
    enc = SlotEncoder(20)
    assert enc.edges(0.01, 0, 1000) == []      # first call only sets the angle
    # one slot is pi / 20 rad: boundaries at 0.15708 and 0.31416 rad; the angle moves
    # 0.01 -> 0.41 rad linearly over cycles 1000..2000
    out = enc.edges(0.41, 1000, 2000)
    expect = [1000 + round((b * math.pi / 20 - 0.01) / 0.4 * 1000) for b in (1, 2)]
    assert out == expect
    # and back over the same two boundaries: two edges again, the later boundary first
    back = enc.edges(0.01, 2000, 3000)
    assert back == [2000 + round((0.41 - b * math.pi / 20) / 0.4 * 1000) for b in (2, 1)]


def test_edges_per_revolution_and_missed_slots():
    enc = SlotEncoder(20)
    enc.edges(0.0, 0, 0)
    assert len(enc.edges(2 * math.pi - 1e-9, 0, 10 ** 6)) == 39   # the 40th edge is at 2 pi
    lossy = SlotEncoder(20, miss=0.25, seed=3)
    lossy.edges(0.0, 0, 0)
    n = len(lossy.edges(200 * math.pi, 0, 10 ** 9))                 # 100 revolutions
    # an edge stays where both slots or neither are missed: 4000 * (0.25^2 + 0.75^2) = 2500
    # expected; the binomial standard deviation is about 31
    assert 2350 < n < 2650
    again = SlotEncoder(20, miss=0.25, seed=3)
    again.edges(0.0, 0, 0)
    assert len(again.edges(200 * math.pi, 0, 10 ** 9)) == n       # seeded: the same slots


def test_config_rejects_bad_values():
    with pytest.raises(ConfigError):
        DriveChainConfig(motor_constant=0.0)
    with pytest.raises(ConfigError):
        DriveChainConfig(encoder_slots=2.5)
    with pytest.raises(ConfigError):
        DriveChainConfig(supply_voltage=float("nan"))
