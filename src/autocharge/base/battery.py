"""Battery state from the base's measured battery voltage (no ROS): state of charge and whether
a charger is connected, for the real robot, whose firmware publishes only the voltage.

The charge is read off a straight line from ``voltage_empty`` (0) to ``voltage_full`` (1), the
same line autocharge.sim.charger.Battery uses in the simulation. A charger is seen by the step it
puts on the terminal voltage (the simulated pad lifts it by ``charge_voltage_rise`` = 0.2 V):
STATUS_CHARGING once the voltage has risen by ``rise_threshold`` above its minimum of the last
``window`` seconds; back to DISCHARGING once it has fallen by ``rise_threshold`` below its
maximum since charging began (the hysteresis keeps a long charge, whose voltage keeps rising,
from reading as discharging when the step leaves the window). While charging, the percentage
is taken from the voltage less ``charge_voltage_rise``; STATUS_FULL when that reaches voltage_full.
A missing, non-finite or implausible voltage gives STATUS_UNKNOWN with the reason.
"""
import collections
import dataclasses
import math

from autocharge.config import ConfigError, check

STATUS_UNKNOWN = "unknown"
STATUS_DISCHARGING = "discharging"
STATUS_CHARGING = "charging"
STATUS_FULL = "full"


@dataclasses.dataclass
class BatteryMonitorConfig:
    voltage_empty: float = 6.6        # [V] pack voltage at 0 % (2S lithium, autocharge.sim.charger's line)
    voltage_full: float = 8.4         # [V] pack voltage at 100 %
    charge_voltage_rise: float = 0.2  # [V] a connected charger lifts the terminal voltage by this
    rise_threshold: float = 0.1       # [V] rise over the recent minimum that means charging, and
                                      # fall below the charging maximum that ends it
    window: float = 10.0              # [s] how far back the recent minimum looks
    stale_timeout: float = 3.0        # [s] no voltage for longer: unknown (firmware: every 1 s)
    voltage_min: float = 3.0          # [V] lower readings are no battery (divider loose, 0 V)
    voltage_max: float = 9.9          # [V] higher readings are implausible (ADC full scale 10 V)

    def __post_init__(self):
        self.voltage_empty = check("voltage_empty", self.voltage_empty, 0.0)
        self.voltage_full = check("voltage_full", self.voltage_full, self.voltage_empty,
                                  low_open=True)
        self.charge_voltage_rise = check("charge_voltage_rise", self.charge_voltage_rise, 0.0)
        self.rise_threshold = check("rise_threshold", self.rise_threshold, 0.0, low_open=True)
        self.window = check("window", self.window, 0.0, low_open=True)
        self.stale_timeout = check("stale_timeout", self.stale_timeout, 0.0, low_open=True)
        self.voltage_min = check("voltage_min", self.voltage_min, 0.0)
        self.voltage_max = check("voltage_max", self.voltage_max, self.voltage_min, low_open=True)
        if not self.voltage_min <= self.voltage_empty < self.voltage_full <= self.voltage_max:
            raise ConfigError("parameters must keep voltage_min <= voltage_empty < voltage_full "
                              "<= voltage_max, got %g, %g, %g, %g" % (
                                  self.voltage_min, self.voltage_empty, self.voltage_full,
                                  self.voltage_max))


@dataclasses.dataclass(frozen=True)
class BatteryReading:
    status: str          # STATUS_UNKNOWN, STATUS_DISCHARGING, STATUS_CHARGING or STATUS_FULL
    voltage: float       # [V] the last good voltage; NaN while STATUS_UNKNOWN
    percentage: float    # [-] state of charge 0..1; NaN while STATUS_UNKNOWN
    reason: str = ""     # why STATUS_UNKNOWN (empty otherwise)


class BatteryMonitor:
    """``update(t, voltage)`` with time [s] and a new voltage [V], or ``voltage=None`` to only
    let time pass (a timer: the reading turns STATUS_UNKNOWN when the voltage stops coming) ->
    BatteryReading."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.charging = False
        self._history = collections.deque()  # [(t [s], V)] good samples of the last window
        self._peak = math.nan                # [V] highest voltage since charging began
        self._bad = ""                       # reason the last sample was rejected

    @property
    def last_time(self):
        """[s] time of the last good voltage, None before one."""
        return self._history[-1][0] if self._history else None

    def update(self, t, voltage=None):
        c = self.cfg
        if voltage is not None:
            self._bad = self._rejected(voltage)
            if not self._bad:
                self._add(float(t), float(voltage))
        if self._bad:
            return BatteryReading(STATUS_UNKNOWN, math.nan, math.nan, self._bad)
        if not self._history:
            return BatteryReading(STATUS_UNKNOWN, math.nan, math.nan, "no battery voltage yet")
        age = t - self._history[-1][0]
        if age > c.stale_timeout:
            return BatteryReading(STATUS_UNKNOWN, math.nan, math.nan,
                                  "no battery voltage for %.1f s" % age)
        v = self._history[-1][1]
        rest = v - c.charge_voltage_rise if self.charging else v  # the charger's lift taken off
        pct = min(1.0, max(0.0, (rest - c.voltage_empty) / (c.voltage_full - c.voltage_empty)))
        status = STATUS_DISCHARGING
        if self.charging:
            status = STATUS_FULL if rest >= c.voltage_full else STATUS_CHARGING
        return BatteryReading(status, v, pct)

    def _rejected(self, voltage):
        """Why ``voltage`` is no battery voltage, or ""."""
        c = self.cfg
        try:
            v = float(voltage)
        except (TypeError, ValueError):
            return "battery voltage %r is not a number" % (voltage,)
        if not math.isfinite(v):
            return "battery voltage %r is not finite" % (v,)
        if not c.voltage_min <= v <= c.voltage_max:
            return "battery voltage %.3f V outside %.1f..%.1f V" % (v, c.voltage_min,
                                                                    c.voltage_max)
        return ""

    def _add(self, t, v):
        c, h = self.cfg, self._history
        if h and t - h[-1][0] > c.stale_timeout:
            h.clear()               # after a gap nothing is known of a charger
            self.charging = False
        while h and h[0][0] < t - c.window:
            h.popleft()             # the minimum is over the recent window only
        if not self.charging and h and v - min(s[1] for s in h) >= c.rise_threshold:
            self.charging = True
            self._peak = v
        elif self.charging and v <= self._peak - c.rise_threshold:
            self.charging = False
            h.clear()               # the discharging minimum starts after the charger left
        elif self.charging:
            self._peak = max(self._peak, v)
        h.append((t, v))
