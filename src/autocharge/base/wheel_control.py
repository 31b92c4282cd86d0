"""PI wheel-speed control: wheel speed targets [rad/s] -> motor PWM (thesis 5.3, 5.4.3).

Thesis 5.4.3: per wheel, e = target - measured, P = Kp e, I += Ki e, PWM = P + I. Here the
integral is taken over time (I += Ki e dt), so the gains do not depend on the control rate:
``kp`` [PWM per rad/s], ``ki`` [PWM per rad] (the integral of a speed error is an angle).
On top of the thesis:
- Output clamped to +-max_pwm.
- Anti-windup by conditional integration (clamping): while the error drives the output past
  the limit, the integral grows only until the output meets the limit; it is also kept inside
  +-max_pwm. So after a stall or a long saturation the wheel does not overshoot by the
  integral piled up meanwhile.
- Stop: a target below ``stop_speed`` means stop: PWM 0 and the integral cleared (also when
  the target changes sign, since the stored effort drives the wrong way).
- Dead-band feed-forward: the thesis's motors only start at PWM 190-200 of 255 (chapter 6).
  With ``deadband_pwm`` > 0, sign(target) * deadband_pwm is added to the PI output, so the PI
  works on the part of the range that moves the wheel instead of integrating up to it.
"""
import dataclasses

from autocharge import geometry, kinematics
from autocharge.config import check
from autocharge.robot_model import from_urdf


@dataclasses.dataclass
class PiConfig:
    kp: float = 6.0             # [PWM per rad/s]
    ki: float = 30.0            # [PWM per rad]
    max_pwm: float = 255.0      # [PWM] output limit (255 = full duty cycle)
    deadband_pwm: float = 0.0   # [PWM] feed-forward sign(target) * deadband_pwm; 0 = off
    stop_speed: float = 0.05    # [rad/s] smaller targets mean stop

    def __post_init__(self):
        self.kp = check("kp", self.kp, 0.0, None)
        self.ki = check("ki", self.ki, 0.0, None)
        self.max_pwm = check("max_pwm", self.max_pwm, 0.0, 255.0, low_open=True)
        self.deadband_pwm = check("deadband_pwm", self.deadband_pwm, 0.0, self.max_pwm)
        self.stop_speed = check("stop_speed", self.stop_speed, 0.0, None)


class PiController:
    """PI speed controller of one wheel; one ``update()`` per control step."""

    def __init__(self, config=None):
        self.config = config if config is not None else PiConfig()
        self.integral = 0.0  # [PWM] the I term, Ki * integral of the error
        self._last_sign = 0  # sign of the previous non-zero target

    def reset(self):
        """Clear the integral (stop)."""
        self.integral = 0.0
        self._last_sign = 0

    def update(self, target, measured, dt):
        """PWM [-max_pwm, max_pwm] for a wheel speed ``target`` and ``measured`` [rad/s] after
        ``dt`` [s] since the previous step (dt = 0: no integration this step).

        Raises ValueError for NaN/inf input or a negative dt; the caller must then stop.
        """
        if not geometry.all_finite(target, measured, dt):
            raise ValueError("PI input not finite: target=%r measured=%r dt=%r"
                             % (target, measured, dt))
        if dt < 0.0:
            raise ValueError("PI step dt=%g s is negative" % dt)
        c = self.config
        if abs(target) < c.stop_speed:
            self.reset()
            return 0.0
        sign = 1 if target > 0 else -1
        if sign != self._last_sign:
            self.integral = 0.0
            self._last_sign = sign

        error = target - measured                              # [rad/s]
        base = sign * c.deadband_pwm + c.kp * error            # feed-forward + P [PWM]
        candidate = _clamp(self.integral + c.ki * error * dt, c.max_pwm)
        out = base + candidate
        # Conditional integration: while the error pushes the output past the limit, the
        # integral grows only up to where the output meets the limit, never beyond (thesis 5.3
        # has no anti-windup; its logs saturated at 255 PWM).
        if out > c.max_pwm and error > 0:
            candidate = max(self.integral, c.max_pwm - base)
        elif out < -c.max_pwm and error < 0:
            candidate = min(self.integral, -c.max_pwm - base)
        self.integral = candidate
        return _clamp(base + self.integral, c.max_pwm)


def _clamp(value, limit):
    return max(-limit, min(limit, value))


@dataclasses.dataclass
class WheelSpeedConfig(PiConfig):
    wheel_radius: float = from_urdf("wheel_radius")          # [m] default: urdf/robot.urdf's
    wheel_separation: float = from_urdf("wheel_separation")  # [m] default: urdf/robot.urdf's

    def __post_init__(self):
        PiConfig.__post_init__(self)
        self.wheel_radius = check("wheel_radius", self.wheel_radius, 0.0, 1.0, low_open=True)
        self.wheel_separation = check("wheel_separation", self.wheel_separation, 0.0, 5.0,
                                      low_open=True)


class WheelSpeedController:
    """Both wheels: body twist -> wheel speed targets (kinematics) -> one PI each."""

    def __init__(self, config=None):
        self.config = config if config is not None else WheelSpeedConfig()
        self.left = PiController(self.config)
        self.right = PiController(self.config)
        self.target_left = 0.0   # [rad/s] last targets, for logging
        self.target_right = 0.0  # [rad/s]

    def targets(self, v, w):
        """Wheel speed targets (left, right) [rad/s] for v [m/s], w [rad/s]."""
        c = self.config
        return kinematics.wheel_speeds(v, w, c.wheel_separation, c.wheel_radius)

    def update(self, v, w, measured_left, measured_right, dt):
        """(left, right) PWM for the twist (v [m/s], w [rad/s]) and the measured wheel
        speeds [rad/s], ``dt`` [s] after the previous step. ValueError on NaN/inf input."""
        if not geometry.all_finite(v, w):
            raise ValueError("twist not finite: v=%r w=%r" % (v, w))
        self.target_left, self.target_right = self.targets(v, w)
        return (self.left.update(self.target_left, measured_left, dt),
                self.right.update(self.target_right, measured_right, dt))

    def stop(self):
        """Clear both integrals and the targets; returns the (0, 0) PWM to send."""
        self.left.reset()
        self.right.reset()
        self.target_left = self.target_right = 0.0
        return 0.0, 0.0

