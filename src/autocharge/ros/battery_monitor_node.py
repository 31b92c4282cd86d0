"""ROS node around autocharge.base.battery: the base's battery_voltage -> battery_state.

Subscribes ``battery_voltage`` (std_msgs/Float32 [V], from the firmware through serial_bridge,
every 1 s; no header, so the arrival time is the sample's time).
Publishes ``battery_state`` (sensor_msgs/BatteryState) for every voltage, and every
``check_period`` while the voltage is missing or bad (then UNKNOWN): voltage [V], percentage
[0..1], power_supply_status CHARGING, FULL, DISCHARGING or UNKNOWN (the docking node counts
CHARGING and FULL as charging); temperature, current, charge and capacity are not measured
(NaN).
"""
import dataclasses
import math
import threading

import rospy
from sensor_msgs.msg import BatteryState
from std_msgs.msg import Float32

from autocharge.base.battery import (STATUS_CHARGING, STATUS_DISCHARGING, STATUS_FULL,
                                     STATUS_UNKNOWN, BatteryMonitor, BatteryMonitorConfig)
from autocharge.config import check
from autocharge.ros import params
from autocharge.ros.publishers import Publisher


_STATUS = {STATUS_UNKNOWN: BatteryState.POWER_SUPPLY_STATUS_UNKNOWN,
           STATUS_DISCHARGING: BatteryState.POWER_SUPPLY_STATUS_DISCHARGING,
           STATUS_CHARGING: BatteryState.POWER_SUPPLY_STATUS_CHARGING,
           STATUS_FULL: BatteryState.POWER_SUPPLY_STATUS_FULL}


@dataclasses.dataclass
class BatteryMonitorNodeConfig(BatteryMonitorConfig):
    check_period: float = 1.0  # [s] how often a missing voltage is looked for

    def __post_init__(self):
        BatteryMonitorConfig.__post_init__(self)
        self.check_period = check("check_period", self.check_period, 0.0, low_open=True)


def to_msg(reading, stamp):
    """BatteryReading -> sensor_msgs/BatteryState stamped ``stamp``."""
    nan = math.nan
    msg = BatteryState(voltage=reading.voltage, percentage=reading.percentage, temperature=nan,
                       current=nan, charge=nan, capacity=nan, design_capacity=nan,
                       power_supply_status=_STATUS[reading.status],
                       power_supply_health=(BatteryState.POWER_SUPPLY_HEALTH_UNKNOWN
                                            if reading.status == STATUS_UNKNOWN
                                            else BatteryState.POWER_SUPPLY_HEALTH_GOOD),
                       power_supply_technology=BatteryState.POWER_SUPPLY_TECHNOLOGY_LIPO,
                       present=reading.status != STATUS_UNKNOWN)
    msg.header.stamp = stamp
    return msg


class BatteryMonitorNode:
    def __init__(self):
        self.config = params.load(BatteryMonitorNodeConfig)
        self.monitor = BatteryMonitor(self.config)
        self.lock = threading.Lock()  # the subscriber and the timer thread
        self.status = None
        self.pub = Publisher("battery_state", BatteryState, queue_size=10)
        self.sub = rospy.Subscriber("battery_voltage", Float32, self.on_voltage, queue_size=10)
        self.timer = rospy.Timer(rospy.Duration(self.config.check_period), self.on_timer)
        rospy.loginfo("battery_monitor: waiting for battery_voltage")

    def on_voltage(self, msg):
        stamp = rospy.Time.now()
        with self.lock:
            self.publish(self.monitor.update(stamp.to_sec(), msg.data), stamp)

    def on_timer(self, _event):
        stamp = rospy.Time.now()
        with self.lock:
            reading = self.monitor.update(stamp.to_sec())
            if reading.status == STATUS_UNKNOWN:  # a fresh reading went out with its voltage
                self.publish(reading, stamp)

    def publish(self, reading, stamp):
        """Publish one reading (lock held); log its state changes and bad input."""
        self.pub.publish(to_msg(reading, stamp))
        if reading.status == STATUS_UNKNOWN:
            rospy.logwarn_throttle(params.WARN_PERIOD, "battery_monitor: %s" % reading.reason)
        if reading.status != self.status:
            rospy.loginfo("battery_monitor: %s -> %s (%.2f V, %.0f %%)", self.status,
                          reading.status, reading.voltage, 100 * reading.percentage)
            self.status = reading.status
        rospy.logdebug("battery_monitor: %s %.3f V %.3f", reading.status, reading.voltage,
                       reading.percentage)
