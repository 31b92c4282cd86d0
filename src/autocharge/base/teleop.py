"""Keyboard teleoperation, one key at a time (thesis 4.3, figure 4.15; no terminal, no ROS).

The key map is teleop_twist_keyboard's (the thesis's joystick function, its reference [52]):
a move key sets a direction ``(x, y, z, th)`` that multiplies the current linear speed
``speed`` [m/s] (x, y, z) and angular speed ``turn`` [rad/s] (th); a speed key scales
``speed``/``turn`` by 10 % and keeps the direction; any other key stops; CTRL-C stops and
quits. The shift keys strafe (y): our differential-drive robot cannot, so y is published as 0
unless ``holonomic`` is set, and J/L then stop.
"""
import dataclasses
import math

from autocharge.config import ConfigError, check

# key -> (x, y, z, th) direction, exactly teleop_twist_keyboard's moveBindings (including its
# '.' = back with th +1 and 'm' = back with th -1).
MOVE_BINDINGS = {
    "i": (1, 0, 0, 0), "o": (1, 0, 0, -1), "j": (0, 0, 0, 1), "l": (0, 0, 0, -1),
    "u": (1, 0, 0, 1), ",": (-1, 0, 0, 0), ".": (-1, 0, 0, 1), "m": (-1, 0, 0, -1),
    "O": (1, -1, 0, 0), "I": (1, 0, 0, 0), "J": (0, 1, 0, 0), "L": (0, -1, 0, 0),
    "U": (1, 1, 0, 0), "<": (-1, 0, 0, 0), ">": (-1, -1, 0, 0), "M": (-1, 1, 0, 0),
    "t": (0, 0, 1, 0), "b": (0, 0, -1, 0),
}
# key -> (factor on speed, factor on turn), teleop_twist_keyboard's speedBindings.
SPEED_BINDINGS = {
    "q": (1.1, 1.1), "z": (0.9, 0.9),
    "w": (1.1, 1.0), "x": (0.9, 1.0),
    "e": (1.0, 1.1), "c": (1.0, 0.9),
}
CTRL_C = "\x03"
NO_KEY = ""  # what update() gets when no key arrived (lets the key timeout run)
STOP = (0, 0, 0, 0)

_HELP = """
Reading from the keyboard and Publishing to Twist!
---------------------------
Moving around:
   u    i    o
   j    k    l
   m    ,    .

For Holonomic mode (strafing), hold down the shift key:
---------------------------
   U    I    O
   J    K    L
   M    <    >

t : up (+z)
b : down (-z)

anything else : stop

q/z : increase/decrease max speeds by 10%
w/x : increase/decrease only linear speed by 10%
e/c : increase/decrease only angular speed by 10%

CTRL-C to quit
"""


@dataclasses.dataclass
class TeleopConfig:
    speed: float = 0.2        # [m/s] initial linear speed (thesis 4.3: 0.2)
    turn: float = 0.7         # [rad/s] initial angular speed (thesis 4.3: 0.7)
    max_speed: float = 0.0    # [m/s] upper limit of speed; 0 = no limit
    max_turn: float = 0.0     # [rad/s] upper limit of turn; 0 = no limit
    repeat_rate: float = 0.0  # [Hz] republish the last command at this rate; 0 = only on a key
    key_timeout: float = 0.0  # [s] stop after this long without a key; 0 = never
    holonomic: bool = False   # publish linear.y of the shift keys (a diff-drive robot cannot)

    def __post_init__(self):
        self.speed = check("speed", self.speed, 0.0, low_open=True)
        self.turn = check("turn", self.turn, 0.0, low_open=True)
        self.max_speed = check("max_speed", self.max_speed, 0.0)
        self.max_turn = check("max_turn", self.max_turn, 0.0)
        self.repeat_rate = check("repeat_rate", self.repeat_rate, 0.0, 1000.0)
        self.key_timeout = check("key_timeout", self.key_timeout, 0.0)
        if not isinstance(self.holonomic, bool):
            raise ConfigError("parameter holonomic=%r must be true or false" % (self.holonomic,))


def help_text(cfg):
    """The help screen shown in the terminal (teleop_twist_keyboard's, plus our notes)."""
    notes = []
    if not cfg.holonomic:
        notes.append("(diff-drive: the sideways part of the shift keys is not sent)")
    if cfg.key_timeout > 0:
        notes.append("(stops %.2g s after the last key)" % cfg.key_timeout)
    return _HELP + "".join(n + "\n" for n in notes)


def _limit(value, limit):
    return min(value, limit) if limit > 0 else value


class KeyTeleop:
    """Key -> velocity command. State: direction, ``speed`` [m/s], ``turn`` [rad/s]."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.speed = _limit(cfg.speed, cfg.max_speed)  # [m/s]
        self.turn = _limit(cfg.turn, cfg.max_turn)     # [rad/s]
        self.direction = STOP                           # (x, y, z, th) multipliers
        self.last_key_time = None                       # [s] time of the last real key
        self.quit = False                               # CTRL-C was pressed

    def update(self, key, t):
        """Handle one key (a 1-character string, or NO_KEY when none arrived) at time ``t`` [s].

        Returns the command ``(vx, vy, vz, wz)``: [m/s] along x, y, z and [rad/s] about z.
        """
        if not isinstance(key, str) or len(key) > 1:
            raise ValueError("key must be one character or NO_KEY, got %r" % (key,))
        if not math.isfinite(t):
            raise ValueError("time %r is not finite" % (t,))
        if key == NO_KEY:
            timeout = self.cfg.key_timeout
            if timeout > 0 and self.last_key_time is not None \
                    and t - self.last_key_time >= timeout:
                self.direction = STOP
            return self.command()
        self.last_key_time = t
        if key in MOVE_BINDINGS:
            self.direction = MOVE_BINDINGS[key]
        elif key in SPEED_BINDINGS:
            fs, ft = SPEED_BINDINGS[key]
            self.speed = _limit(self.speed * fs, self.cfg.max_speed)
            self.turn = _limit(self.turn * ft, self.cfg.max_turn)
        else:
            self.direction = STOP
            if key == CTRL_C:
                self.quit = True
        return self.command()

    def command(self):
        """Current ``(vx, vy, vz, wz)`` [m/s, m/s, m/s, rad/s]."""
        x, y, z, th = self.direction
        vy = y * self.speed if self.cfg.holonomic else 0.0
        return (float(x * self.speed), float(vy), float(z * self.speed), float(th * self.turn))

    def status(self):
        """One line with the current speeds, as teleop_twist_keyboard prints it."""
        line = "currently:\tspeed %.3g\tturn %.3g" % (self.speed, self.turn)
        if self.cfg.max_speed > 0 and self.speed >= self.cfg.max_speed:
            line += "\t(linear speed limit reached)"
        if self.cfg.max_turn > 0 and self.turn >= self.cfg.max_turn:
            line += "\t(angular speed limit reached)"
        return line

