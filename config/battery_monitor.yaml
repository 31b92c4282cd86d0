# battery_monitor node: the base's battery_voltage (std_msgs/Float32 [V], once a second from the
# firmware) -> battery_state (sensor_msgs/BatteryState) with the charge and whether a charger
# is connected. The voltage line and the charger's rise match the simulation (config/sim.yaml).

# Pack voltage at 0 % charge [V] (2S lithium). Default 6.6.
voltage_empty: 6.6
# Pack voltage at 100 % charge [V]. Default 8.4.
voltage_full: 8.4
# How much a connected charger lifts the terminal voltage [V]; taken off the voltage for the
# percentage while charging. Default 0.2 (the simulated pad).
charge_voltage_rise: 0.2
# Rise above the minimum of the last `window` seconds that means a charger is connected, and
# fall below the highest voltage since charging began that means it left [V]. Above the
# reading's noise, below charge_voltage_rise. Default 0.1.
rise_threshold: 0.1
# How far back the minimum for the charger's step looks [s]: a slower rise is no charger.
# Default 10.
window: 10.0
# No battery_voltage for longer than this: status UNKNOWN [s]. Default 3 (three periods).
stale_timeout: 3.0
# Readings below this are no battery (a loose divider reads 0 V): UNKNOWN [V]. Default 3.
voltage_min: 3.0
# Readings above this are implausible (the ADC's full scale is 10 V): UNKNOWN [V]. Default 9.9.
voltage_max: 9.9
# How often a missing voltage is looked for; UNKNOWN goes out at this period then [s].
# Default 1.
check_period: 1.0
