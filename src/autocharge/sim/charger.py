"""Wireless charging in the simulation (no ROS): when does the robot charge, and its battery.

The thesis ends with the robot "above the virtual charging station" (chapter 6); here that
station is real: a floor pad per dock (autocharge.docking.database) and a receiver under the robot
(``charging_link``). The robot charges while the receiver's centre is within ``tolerance`` of
the pad's centre (radial, in the floor plane), its heading within ``heading_tolerance`` of
facing the tag squarely, and it stands still: what a wireless charger's alignment window
demands. Judged from ground truth, never from what the docking controller believes.
"""
import dataclasses
import math
from typing import Optional

import numpy as np

from autocharge.config import check
from autocharge.geometry import wrap_angle


@dataclasses.dataclass
class ChargingConfig:
    tolerance: float = 0.02           # [m] receiver centre to pad centre, radial, floor plane
    heading_tolerance: float = math.radians(5.0)  # [rad] from facing the tag squarely
    stop_speed: float = 0.005         # [m/s] the receiver slower than this counts as standing
    stop_turn_rate: float = 0.02      # [rad/s] and turning slower than this

    def __post_init__(self):
        self.tolerance = check("charge_tolerance", self.tolerance, 0.0, 1.0, low_open=True)
        self.heading_tolerance = check("charge_heading_tolerance", self.heading_tolerance, 0.0,
                                       math.pi, low_open=True)
        self.stop_speed = check("charge_stop_speed", self.stop_speed, 0.0, low_open=True)
        self.stop_turn_rate = check("charge_stop_turn_rate", self.stop_turn_rate, 0.0, low_open=True)


def pad_offset(dock, receiver_world):
    """(along [m], across [m]) of the receiver's centre from the dock's pad centre, in the
    station frame (along: towards the tag is negative; across: station y)."""
    px, py = dock.pad_in_world()
    dx, dy = receiver_world[0] - px, receiver_world[1] - py
    c, s = math.cos(dock.yaw), math.sin(dock.yaw)
    return c * dx + s * dy, -s * dx + c * dy


def is_charging(cfg, dock, receiver_world, robot_yaw, speed, turn_rate):
    """True when the robot charges on ``dock``'s pad: receiver position (x, y) [m] in the world,
    heading [rad] in the world, receiver speed [m/s] and turn rate [rad/s]."""
    along, across = pad_offset(dock, receiver_world)
    facing = wrap_angle(robot_yaw - (dock.yaw + math.pi))  # facing the tag squarely: 0
    return (math.hypot(along, across) <= cfg.tolerance and abs(facing) <= cfg.heading_tolerance
            and abs(speed) < cfg.stop_speed and abs(turn_rate) < cfg.stop_turn_rate)


@dataclasses.dataclass
class BatteryConfig:
    initial: float = 0.5              # [-] state of charge at the start, 0..1
    charge_rate: float = 0.005        # [1/s] state of charge gained per second on the pad
    discharge_rate: float = 0.0002    # [1/s] state of charge lost per second off the pad
    voltage_empty: float = 6.6        # [V] pack voltage at 0 % (2S lithium, as the thesis's 7.4 V)
    voltage_full: float = 8.4         # [V] pack voltage at 100 %
    charge_voltage_rise: float = 0.2  # [V] the charger lifts the terminal voltage by this

    def __post_init__(self):
        self.initial = check("battery_initial", self.initial, 0.0, 1.0)
        self.charge_rate = check("battery_charge_rate", self.charge_rate, 0.0)
        self.discharge_rate = check("battery_discharge_rate", self.discharge_rate, 0.0)
        self.voltage_empty = check("battery_voltage_empty", self.voltage_empty, 0.0)
        self.voltage_full = check("battery_voltage_full", self.voltage_full, self.voltage_empty,
                                  low_open=True)
        self.charge_voltage_rise = check("battery_charge_voltage_rise", self.charge_voltage_rise, 0.0)


class Battery:
    """State of charge [0..1] and terminal voltage [V]; ``update(t, charging)`` with time [s]."""

    def __init__(self, cfg):
        self.cfg = cfg
        self.level = cfg.initial
        self.charging = False
        self._t = None

    def update(self, t, charging):
        if self._t is not None and t > self._t:
            rate = self.cfg.charge_rate if charging else -self.cfg.discharge_rate
            self.level = min(1.0, max(0.0, self.level + rate * (t - self._t)))
        self._t, self.charging = t, bool(charging)

    @property
    def voltage(self):
        c = self.cfg
        v = c.voltage_empty + (c.voltage_full - c.voltage_empty) * self.level
        return v + (c.charge_voltage_rise if self.charging else 0.0)


@dataclasses.dataclass
class ChargingState:
    """What ``Charger.update`` found: the dock charged on (its id, None: none) and whether
    that changed with this update."""
    dock: Optional[str]
    changed: bool

    @property
    def charging(self):
        return self.dock is not None


def receiver_motion(receiver, base, lin, ang):
    """(speed [m/s] in the floor plane, heading [rad]) of the receiver: its pose ``receiver``
    and base_link's ``base`` (4x4, world), base_link's twist ``lin`` [m/s], ``ang`` [rad/s]
    (world axes, as pybullet reports it)."""
    # the receiver's speed: base_link's plus the turn's lever arm
    offset = base[:3, :3].T @ (receiver[:3, 3] - base[:3, 3])
    speed = float(np.linalg.norm((lin + np.cross(ang, offset))[:2]))
    yaw = float(np.arctan2(receiver[1, 0], receiver[0, 0]))
    return speed, yaw


class Charger:
    """The receiver on the pads and the battery it charges: ``update(t, ...)`` once per
    battery period, from ground truth."""

    def __init__(self, charging_cfg, battery_cfg):
        self.cfg = charging_cfg
        self.battery_cfg = battery_cfg
        self.battery = Battery(battery_cfg)
        self.dock = ""  # id of the dock charged on, None: none ("": not judged yet)

    def reset(self):
        """The battery back at its initial charge (the dock judged at the next update)."""
        self.battery = Battery(self.battery_cfg)

    def update(self, t, docks, receiver, base, lin, ang):
        """Judge charging at time ``t`` [s] on ``docks`` (Dock objects, the first that charges
        wins) from the receiver's and base_link's poses (4x4, world) and base_link's twist
        ``lin`` [m/s], ``ang`` [rad/s]; steps the battery. Returns a ChargingState."""
        speed, yaw = receiver_motion(receiver, base, lin, ang)
        turn_rate = float(ang[2])
        dock = next((d.id for d in docks
                     if is_charging(self.cfg, d, receiver[:2, 3], yaw, speed, turn_rate)), None)
        changed = dock != self.dock
        self.dock = dock
        self.battery.update(t, dock is not None)
        return ChargingState(dock, changed)
