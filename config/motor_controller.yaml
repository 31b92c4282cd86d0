# motor_controller node: PI wheel-speed control (thesis 5.3, 5.4.3). The wheel dimensions
# (wheel_radius [m], wheel_separation [m]) come from config/robot.yaml.

# Proportional gain [PWM per rad/s]. Default 6.
kp: 6.0
# Integral gain [PWM per rad] (the integral of a wheel-speed error over time is an angle).
# Default 30.
ki: 30.0
# Output limit [PWM]; 255 is the Arduino's full duty cycle. Default 255.
max_pwm: 255.0
# Dead-band feed-forward [PWM]: added as sign(target) * deadband_pwm whenever a wheel's target
# is non-zero. The thesis's motors only start at PWM 190-200 of 255. Default 0 (off).
deadband_pwm: 0.0
# Wheel-speed targets below this are a stop [rad/s]: PWM 0 and the integral cleared.
# Default 0.05.
stop_speed: 0.05
# Stop when no cmd_vel arrived for this long [s]. Default 0.5.
cmd_timeout: 0.5
# Stop when no wheel_speeds arrived for this long [s]. Default 0.5.
speed_timeout: 0.5
# Control rate [Hz]; 0 runs one step per wheel_speeds message. Default 10.
rate: 10.0
