"""PI wheel-speed control (thesis 5.3, 5.4.3) on a first-order motor model defined here:
step response, anti-windup after saturation, integral reset on stop, dead-band feed-forward,
clamping, both wheels from a twist, and the loop closed through the odometry's tick counts."""
import math
import pathlib

import pytest
import yaml

from autocharge.config import ConfigError
from autocharge.base.odometry import Odometry, OdometryConfig
from autocharge.base.wheel_control import PiConfig, PiController, WheelSpeedController
from autocharge.robot_model import package_robot

DT = 0.1            # [s] control period (the firmware's 10 Hz encoder messages)
SPEED_TOL = 0.05    # [rad/s] steady-state error allowed
STEP_OVERSHOOT = 1.05   # [-] peak / target allowed for a step that does not saturate
WINDUP_PEAK = 1.8       # [-] peak / target allowed after 2 s of a blocked wheel
RECOVERY_PEAK = 1.3     # [-] peak / target allowed once a saturated target becomes reachable
REPO = pathlib.Path(__file__).resolve().parents[2]


class WheelPlant:
    """DC motor + wheel as a first-order lag: tau dw/dt = gain * u_eff - w [rad/s], where
    u_eff is the PWM beyond the dead band (the thesis's wheels start only at 190-200)."""

    def __init__(self, gain=0.1, tau=0.12, deadband=0.0):
        self.gain = gain          # [rad/s per PWM]
        self.tau = tau            # [s]
        self.deadband = deadband  # [PWM]
        self.speed = 0.0          # [rad/s]
        self.angle = 0.0          # [rad] wheel angle, for tick counting

    def step(self, pwm, dt, blocked=False, substeps=20):
        """Apply ``pwm`` for ``dt`` [s]; returns the mean speed over it [rad/s], which is what
        counting ticks over the interval measures."""
        u_eff = math.copysign(max(0.0, abs(pwm) - self.deadband), pwm)
        h = dt / substeps
        start = self.angle
        for _ in range(substeps):
            if blocked:
                self.speed = 0.0
            else:
                self.speed += (self.gain * u_eff - self.speed) * h / self.tau
            self.angle += self.speed * h
        return (self.angle - start) / dt


class NaivePi:
    """The thesis's PI as written (I += Ki e, here with dt) with the output clamped but no
    anti-windup: the reference that shows what the anti-windup prevents."""

    def __init__(self, kp, ki):
        self.kp, self.ki, self.integral = kp, ki, 0.0

    def update(self, target, measured, dt):
        e = target - measured
        self.integral += self.ki * e * dt
        return max(-255.0, min(255.0, self.kp * e + self.integral))


def run(controller, plant, target, duration, blocked_until=0.0):
    """Closed loop at DT; returns [(t, pwm, measured)] with t the end of each period."""
    measured, out = 0.0, []
    for i in range(int(round(duration / DT))):
        t = i * DT
        pwm = controller.update(target, measured, DT)
        measured = plant.step(pwm, DT, blocked=t < blocked_until - 1e-9)
        out.append((t + DT, pwm, measured))
    return out


def first_time_within(trace, target, rel=0.1):
    return next(t for t, _, m in trace if abs(m - target) <= rel * abs(target))


def test_step_response_converges_without_overshoot():
    trace = run(PiController(), WheelPlant(), 10.0, 3.0)
    assert abs(trace[-1][2] - 10.0) < SPEED_TOL
    assert max(m for _, _, m in trace) <= STEP_OVERSHOOT * 10.0
    assert first_time_within(trace, 10.0) <= 1.0  # measured 0.8 s with kp 6, ki 30
    # steady state needs 100 PWM on this plant (10 rad/s / 0.1): the integral holds it
    assert trace[-1][1] == pytest.approx(100.0, abs=1.0)


def test_backwards_step_mirrors_forwards():
    fwd = run(PiController(), WheelPlant(), 10.0, 2.0)
    back = run(PiController(), WheelPlant(), -10.0, 2.0)
    for (_, u1, m1), (_, u2, m2) in zip(fwd, back):
        assert u2 == pytest.approx(-u1, abs=1e-9) and m2 == pytest.approx(-m1, abs=1e-9)


def test_no_windup_overshoot_after_a_blocked_wheel():
    # Wheel held for 2 s with a 10 rad/s target: the output saturates at 255.
    pi = PiController()
    trace = run(pi, WheelPlant(), 10.0, 6.0, blocked_until=2.0)
    assert max(u for t, u, _ in trace if t <= 2.0) == 255.0
    assert abs(pi.integral) <= 255.0
    after = [(t, u, m) for t, u, m in trace if t > 2.0]
    peak = max(m for _, _, m in after)
    # the integral stopped where the output met 255 (255 - kp * 10 = 195 PWM, where 100 PWM
    # holds the target), so some overshoot remains: measured 16.7 rad/s
    assert peak <= WINDUP_PEAK * 10.0
    assert abs(after[-1][2] - 10.0) < SPEED_TOL
    # The same loop without anti-windup runs the wheel to the plant's top speed (25.5 rad/s):
    # the bound above is one a plain PI fails.
    naive = run(NaivePi(6.0, 30.0), WheelPlant(), 10.0, 6.0, blocked_until=2.0)
    assert max(m for t, _, m in naive if t > 2.0) > 2.4 * 10.0


def recover(controller):
    """30 rad/s (above the plant's 25.5 rad/s top speed) for 2 s, then 10 rad/s; returns the
    measured speeds after the change."""
    plant, measured, out = WheelPlant(), 0.0, []
    for i in range(60):
        target = 30.0 if i < 20 else 10.0
        measured = plant.step(controller.update(target, measured, DT), DT)
        if i >= 20:
            out.append(measured)
    return out


def test_no_windup_overshoot_after_an_unreachable_target():
    # From 0.3 s after the change on (the plant alone needs that to slow from 25.5 rad/s:
    # e^(-0.3 / 0.12) leaves 8 % of the difference), the speed stays near the new target.
    ours = recover(PiController())
    assert max(ours[3:]) <= RECOVERY_PEAK * 10.0   # measured 12.1 rad/s
    assert abs(ours[-1] - 10.0) < SPEED_TOL
    naive = recover(NaivePi(6.0, 30.0))
    assert max(naive[3:]) > 2.0 * 10.0              # 20.7 rad/s: the wound-up integral


def test_integral_reset_on_stop():
    pi = PiController()
    run(pi, WheelPlant(), 10.0, 3.0)
    assert pi.integral == pytest.approx(100.0, abs=1.0)
    assert pi.update(0.0, 9.0, DT) == 0.0     # stop: PWM 0 whatever the wheel still does
    assert pi.integral == 0.0
    assert pi.update(0.04, 0.0, DT) == 0.0    # below stop_speed (0.05 rad/s) is a stop too
    # a restart behaves like a fresh controller
    fresh = PiController()
    for measured in (0.0, 3.0, 6.0):
        assert pi.update(10.0, measured, DT) == pytest.approx(fresh.update(10.0, measured, DT))


def test_integral_cleared_when_the_target_changes_sign():
    pi = PiController()
    run(pi, WheelPlant(), 10.0, 3.0)
    # first backwards step: P only (kp * e = 6 * (-5 - 10) = -90) plus a fresh integral
    # ki * e * dt = 30 * -15 * 0.1 = -45
    assert pi.update(-5.0, 10.0, DT) == pytest.approx(-135.0)


def test_deadband_feed_forward_reaches_the_target_faster():
    # Plant that moves only beyond 190 PWM, then 0.3 rad/s per PWM (top speed 19.5 rad/s).
    plain = run(PiController(PiConfig(deadband_pwm=0.0)), WheelPlant(0.3, 0.12, 190.0),
                10.0, 3.0)
    ff = run(PiController(PiConfig(deadband_pwm=190.0)), WheelPlant(0.3, 0.12, 190.0),
             10.0, 3.0)
    t_plain, t_ff = first_time_within(plain, 10.0), first_time_within(ff, 10.0)
    assert t_ff <= 0.5 * t_plain   # measured 0.2 s against 1.1 s
    # the plain PI spends its first steps below the dead band, the wheel standing
    assert plain[0][2] == 0.0 and ff[0][2] > 0.0
    for trace in (plain, ff):
        assert abs(trace[-1][2] - 10.0) < SPEED_TOL


def test_output_is_clamped():
    pi = PiController()
    assert pi.update(1000.0, 0.0, DT) == 255.0
    assert pi.update(1000.0, 0.0, DT) == 255.0
    assert PiController().update(-1000.0, 0.0, DT) == -255.0
    small = PiController(PiConfig(max_pwm=100.0, deadband_pwm=90.0))
    assert small.update(50.0, 0.0, DT) == 100.0
    # feed-forward alone: P = I = 0 at the target, 90 PWM in the target's direction
    assert PiController(PiConfig(deadband_pwm=90.0)).update(-3.0, -3.0, 0.0) == -90.0


def test_dt_zero_does_not_integrate():
    pi = PiController()
    assert pi.update(10.0, 0.0, 0.0) == pytest.approx(60.0)  # kp * e
    assert pi.integral == 0.0


@pytest.mark.parametrize("args", [
    (float("nan"), 0.0, DT), (1.0, float("inf"), DT), (1.0, 0.0, float("nan")), (1.0, 0.0, -DT),
])
def test_bad_input_raises(args):
    with pytest.raises(ValueError):
        PiController().update(*args)


@pytest.mark.parametrize("field, value", [
    ("kp", -1.0), ("ki", float("nan")), ("max_pwm", 0.0), ("max_pwm", 300.0),
    ("deadband_pwm", 256.0), ("stop_speed", -0.1),
])
def test_bad_config_is_refused(field, value):
    with pytest.raises(ConfigError):
        PiConfig(**{field: value})


def test_wheel_targets_from_a_twist():
    c = WheelSpeedController()
    # straight 0.1 m/s: both wheels 0.1 / 0.0325 = 3.0769231 rad/s
    assert c.targets(0.1, 0.0) == pytest.approx((3.0769231, 3.0769231), abs=1e-6)
    # turn in place 1 rad/s: wheels -+ (0.14 / 2) / 0.0325 = 2.1538462 rad/s
    assert c.targets(0.0, 1.0) == pytest.approx((-2.1538462, 2.1538462), abs=1e-6)
    # first step (dt 0, nothing measured): kp * target each
    left, right = c.update(0.0, 1.0, 0.0, 0.0, 0.0)
    assert (left, right) == pytest.approx((-6 * 2.1538462, 6 * 2.1538462), abs=1e-5)
    assert c.stop() == (0.0, 0.0)
    assert c.left.integral == c.right.integral == 0.0
    with pytest.raises(ValueError):
        c.update(float("nan"), 0.0, 0.0, 0.0, DT)


def test_unequal_motors_drive_straight():
    # Thesis 5.3: two motors are never clones. Right one 20 % weaker: both reach the target.
    c = WheelSpeedController()
    plants = WheelPlant(gain=0.10), WheelPlant(gain=0.08)
    measured = (0.0, 0.0)
    for _ in range(30):
        pwm = c.update(0.2, 0.0, measured[0], measured[1], DT)
        measured = (plants[0].step(pwm[0], DT), plants[1].step(pwm[1], DT))
    target = 0.2 / 0.0325
    assert measured == pytest.approx((target, target), abs=SPEED_TOL)


def test_loop_through_tick_counts():
    # The controller against what the odometry measures: 20 ticks/rev (one edge per slot,
    # the coarsest case) counted every 0.1 s, so the measured speed jumps in steps of
    # 3.14 rad/s. At 0.15 m/s (4.6 rad/s, 1.5 ticks a period) the distance still follows.
    odo = Odometry(OdometryConfig(ticks_per_revolution=20))
    c = WheelSpeedController()
    plants = WheelPlant(gain=0.10), WheelPlant(gain=0.09)
    rad_per_tick = 2 * math.pi / 20
    counted = [0, 0]
    odo.update(0, 0, 0.0)
    measured = (0.0, 0.0)
    for i in range(100):
        pwm = c.update(0.15, 0.0, measured[0], measured[1], DT)
        ticks = []
        for k, plant in enumerate(plants):
            plant.step(pwm[k], DT)
            total = int(plant.angle / rad_per_tick)
            ticks.append(total - counted[k])
            counted[k] = total
        state = odo.update(ticks[0], ticks[1], (i + 1) * DT)
        measured = (state.wl, state.wr)
    # 10 s at 0.15 m/s = 1.5 m, less the first ~0.5 s of spin-up
    assert odo.x == pytest.approx(1.5, abs=0.1)
    assert abs(odo.yaw) < 0.15   # [rad] heading kept within ~9 deg by the per-wheel loops


def test_yaml_defaults_match_the_node_config():
    from autocharge.ros.motor_controller_node import MotorControllerNodeConfig
    default = MotorControllerNodeConfig()
    fields = set(vars(default))
    values = yaml.safe_load((REPO / "config" / "motor_controller.yaml").read_text())
    robot = yaml.safe_load((REPO / "config" / "robot.yaml").read_text())
    values.update({k: v for k, v in robot.items() if k in fields})
    assert "wheel_radius" not in values and "wheel_separation" not in values  # the URDF's
    model = package_robot()
    values.update(wheel_radius=model.wheel_radius, wheel_separation=model.wheel_separation)
    assert sorted(values) == sorted(fields)  # every parameter documented
    for key, value in values.items():
        assert getattr(default, key) == value, key
