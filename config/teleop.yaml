# teleop_keyboard node: teleop_twist_keyboard's keys -> cmd_vel (thesis 4.3, figure 4.15).

# [m/s]: linear speed at start; q/z and w/x scale it by 10 %. Default 0.2 (thesis 4.3).
speed: 0.2
# [rad/s]: angular speed at start; q/z and e/c scale it by 10 %. Default 0.7 (thesis 4.3).
turn: 0.7
# [m/s]: upper limit of the linear speed (also clamps ~speed); 0 = no limit. Default 0.0.
max_speed: 0.0
# [rad/s]: upper limit of the angular speed (also clamps ~turn); 0 = no limit. Default 0.0.
max_turn: 0.0
# [Hz]: republish the last command at this rate (for bases that stop without commands);
# 0 = publish only when a key is pressed. Default 0.0.
repeat_rate: 0.0
# [s]: stop (publish a zero Twist) after this long without a key; 0 = never. Default 0.0.
key_timeout: 0.0
# [bool]: publish linear.y of the shift (strafing) keys; false for our differential-drive
# robot, whose J/L then stop. Default false.
holonomic: false
