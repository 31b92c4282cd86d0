"""autocharge.base.battery: percentage, charger detection and bad input, expectations by hand
(defaults: 6.6 V empty, 8.4 V full, 0.2 V charger rise, 0.1 V threshold, 10 s window, 3 s stale)."""
import math
from pathlib import Path

import pytest

from autocharge.base.battery import (STATUS_CHARGING, STATUS_DISCHARGING, STATUS_FULL,
                                     STATUS_UNKNOWN, BatteryMonitor, BatteryMonitorConfig)
from autocharge.config import ConfigError

REPO = Path(__file__).resolve().parents[2]
PCT_TOL = 1e-9    # [-] exact arithmetic on the line
PERIOD = 1.0      # [s] the firmware's battery_voltage period


def feed(monitor, voltages, t0=0.0):
    """Readings of ``voltages`` [V] sent every PERIOD from t0 [s]."""
    return [monitor.update(t0 + i * PERIOD, v) for i, v in enumerate(voltages)]


def test_percentage_on_the_line():
    m = BatteryMonitor(BatteryMonitorConfig())
    r = m.update(0.0, 7.5)   # (7.5 - 6.6) / (8.4 - 6.6) = 0.5
    assert r.status == STATUS_DISCHARGING and r.voltage == 7.5 and r.reason == ""
    assert r.percentage == pytest.approx(0.5, abs=PCT_TOL)
    assert BatteryMonitor(BatteryMonitorConfig()).update(0.0, 6.0).percentage == 0.0  # clamped
    assert BatteryMonitor(BatteryMonitorConfig()).update(0.0, 9.0).percentage == 1.0


def test_charger_step_reads_charging_with_its_rise_taken_off():
    m = BatteryMonitor(BatteryMonitorConfig())
    r = feed(m, [7.50, 7.50, 7.49, 7.69])
    assert [x.status for x in r] == [STATUS_DISCHARGING] * 3 + [STATUS_CHARGING]
    # 7.69 - 0.2 = 7.49 on the line: (7.49 - 6.6) / 1.8 = 0.49444...
    assert r[-1].percentage == pytest.approx(0.89 / 1.8, abs=PCT_TOL)


def test_rise_below_threshold_is_not_charging():
    m = BatteryMonitor(BatteryMonitorConfig())
    assert feed(m, [7.50, 7.59, 7.55, 7.58])[-1].status == STATUS_DISCHARGING  # at most 0.09 V


def test_slow_rise_spread_over_more_than_the_window_is_not_charging():
    # 0.005 V/s for 60 s: 0.3 V in all, but 0.05 V within any 10 s window
    m = BatteryMonitor(BatteryMonitorConfig())
    r = feed(m, [7.0 + 0.005 * i for i in range(61)])
    assert all(x.status == STATUS_DISCHARGING for x in r)


def test_long_charge_stays_charging_until_the_charger_leaves():
    # the simulated charger's pad (autocharge.sim.charger): +0.2 V, then 0.005/s of 1.8 V = 9 mV/s for 60 s, then the step back
    m = BatteryMonitor(BatteryMonitorConfig())
    feed(m, [7.5] * 5)
    charge = [7.7 + 0.009 * i for i in range(61)]
    r = feed(m, charge, t0=5.0)
    assert all(x.status == STATUS_CHARGING for x in r)
    peak = charge[-1]                              # 8.24 V
    r = feed(m, [peak - 0.2], t0=66.0)             # charger removed: 0.2 V drop >= 0.1 V
    assert r[0].status == STATUS_DISCHARGING
    assert r[0].percentage == pytest.approx((8.04 - 6.6) / 1.8, abs=PCT_TOL)


def test_full_while_charging_at_the_full_voltage():
    m = BatteryMonitor(BatteryMonitorConfig())
    r = feed(m, [8.3, 8.5, 8.65])                  # charging from 8.5; 8.65 - 0.2 >= 8.4
    assert [x.status for x in r] == [STATUS_DISCHARGING, STATUS_CHARGING, STATUS_FULL]
    assert r[-1].percentage == 1.0


def test_non_finite_and_implausible_voltages_are_unknown_with_a_reason():
    m = BatteryMonitor(BatteryMonitorConfig())
    m.update(0.0, 7.5)
    for bad, words in ((math.nan, "not finite"), (math.inf, "not finite"),
                       (0.0, "outside"), (12.0, "outside"), ("x", "not a number")):
        r = m.update(1.0, bad)
        assert r.status == STATUS_UNKNOWN and words in r.reason
        assert math.isnan(r.voltage) and math.isnan(r.percentage)
    assert m.update(2.0, 7.5).status == STATUS_DISCHARGING   # good again with the next good voltage


def test_stale_voltage_is_unknown():
    m = BatteryMonitor(BatteryMonitorConfig())
    assert m.update(0.0).status == STATUS_UNKNOWN           # nothing yet
    m.update(0.0, 7.5)
    assert m.update(3.0).status == STATUS_DISCHARGING       # 3 s old: still fresh
    r = m.update(3.5)
    assert r.status == STATUS_UNKNOWN and "3.5 s" in r.reason


def test_gap_forgets_the_charger():
    m = BatteryMonitor(BatteryMonitorConfig())
    assert feed(m, [7.5, 7.7])[-1].status == STATUS_CHARGING
    # 5 s without voltage (> 3 s stale), then a reading: no step is seen any more
    assert m.update(6.0, 7.7).status == STATUS_DISCHARGING


@pytest.mark.parametrize("kwargs", [dict(voltage_full=6.0), dict(rise_threshold=0.0),
                                    dict(window=0.0), dict(voltage_max=8.0),
                                    dict(stale_timeout=math.nan)])
def test_bad_config_is_rejected(kwargs):
    with pytest.raises(ConfigError):
        BatteryMonitorConfig(**kwargs)


def test_yaml_defaults_match_the_node_config_and_the_simulated_battery():
    import yaml
    from autocharge.sim.charger import BatteryConfig
    from autocharge.ros.battery_monitor_node import BatteryMonitorNodeConfig
    values = yaml.safe_load((REPO / "config" / "battery_monitor.yaml").read_text())
    default = BatteryMonitorNodeConfig()
    assert sorted(values) == sorted(vars(default))  # every parameter documented
    for key, value in values.items():
        assert getattr(default, key) == value, key
    sim = BatteryConfig()
    assert (default.voltage_empty, default.voltage_full, default.charge_voltage_rise) == \
        (sim.voltage_empty, sim.voltage_full, sim.charge_voltage_rise)


def test_battery_state_message():
    from sensor_msgs.msg import BatteryState
    from autocharge.ros.battery_monitor_node import to_msg
    from autocharge.base.battery import BatteryReading
    import rospy
    msg = to_msg(BatteryReading(STATUS_CHARGING, 7.7, 0.5), rospy.Time(12, 5))
    assert msg.power_supply_status == BatteryState.POWER_SUPPLY_STATUS_CHARGING
    assert (msg.voltage, msg.percentage, msg.present) == (7.7, 0.5, True)
    assert math.isnan(msg.current) and msg.header.stamp == rospy.Time(12, 5)
    assert to_msg(BatteryReading(STATUS_FULL, 8.6, 1.0), rospy.Time(1)).power_supply_status == \
        BatteryState.POWER_SUPPLY_STATUS_FULL
    msg = to_msg(BatteryReading(STATUS_UNKNOWN, math.nan, math.nan, "stale"), rospy.Time(1))
    assert msg.power_supply_status == BatteryState.POWER_SUPPLY_STATUS_UNKNOWN
    assert not msg.present and math.isnan(msg.voltage)
