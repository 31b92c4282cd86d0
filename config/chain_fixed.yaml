# The drive chain fixed as the thesis proposes (6.2): the 7.4 V supply (2S lithium) and the PI
# controller's dead-band feed-forward. Loaded by sim_docking.launch drive:=firmware after the
# nodes' own files: pybullet_bridge/drive_chain is the simulated hardware
# (autocharge.sim.firmware_drive.DriveChainConfig), motor_controller the host's PI controller.
pybullet_bridge:
  drive_chain:
    # Motor supply at the L298N [V]. Default 4.8.
    supply_voltage: 7.4
    # L298N voltage drop [V]. Default 2.0.
    driver_drop: 2.0
    # Motor constant at the wheel, gear included [N m/A] = [V s/rad]. Default 0.2.
    motor_constant: 0.2
    # Armature resistance [ohm]. Default 7.5.
    motor_resistance: 7.5
    # Coulomb friction in each wheel joint (gearbox) [N m]: with the values above the wheels
    # start at PWM 101 at 7.4 V, 195 at 4.8 V. Default 0.057.
    friction_torque: 0.057
    # L298N channel current limit [A] (the torque limit is motor_constant times it). Default 2.0.
    current_limit: 2.0
    # Right motor's torque per amp against the left's [-]: two motors are never equal.
    # Default 0.95.
    right_motor_gain: 0.95
    # Slots of each encoder disc; both edges count (40 ticks/rev). Default 20.
    encoder_slots: 20
    # Chance the LM393 sensor misses a slot (two edges lost) [-]. Default 0.
    missed_slot_probability: 0.0
    # Battery divider on A0: pin voltage / battery voltage [-]. Default 0.5.
    battery_divider: 0.5
    # Longest wall-clock wait for the host's answer to a firmware message [s]. Default 1.0.
    reply_timeout: 1.0
motor_controller:
  # Dead-band feed-forward [PWM]: the wheels start at PWM 101 at 7.4 V. Default of the file 0.
  deadband_pwm: 101.0
  # One PI step per wheel_speeds message (one per firmware period): the co-simulation answers
  # each wheel_encoder with one motor_pwm, in lockstep [Hz]. 0 = per message.
  rate: 0.0
  # PI gains [PWM per rad/s], [PWM per rad]: the controller's defaults (config/motor_controller.yaml).
  kp: 6.0
  ki: 30.0
docking:
  measurement:
    # The station's orientation from the tag's normal, not from odometry plus the start
    # heading (the thesis's way): this robot's odometry drifts in heading (slip, 0.036 rad per
    # tick), and a drifted orientation is never corrected by a fresh look at the tag.
    # ("odom" or "tag") Default of distance_angle.yaml odom.
    orientation_source: tag
    # Wall clock a camera frame's odom lookup may wait [s]: the odometry of this robot comes at
    # 10 Hz from the firmware, so a frame's odom is in only after the next wheel_encoder, and
    # the co-simulation runs near real time. Default of distance_angle.yaml 0.2.
    tf_timeout: 2.0
  smooth:
    # The end pose tolerances of the smooth controller, for this robot's odometry: one encoder
    # tick on one wheel turns its heading by 2 pi r / 40 / separation = 0.036 rad, so the
    # default 0.014 rad cannot be resolved (retry after retry). Still well inside what charging
    # needs (0.02 m, 5 deg). [rad] Default of docking_smooth.yaml 0.014.
    heading_tolerance: 0.04
    # [m] lateral end tolerance. Default of docking_smooth.yaml 0.004.
    lateral_tolerance: 0.008
    # Approaches begun again after the first [-]: this robot turns sluggishly near its dead
    # band, so a near, off-axis start may need more than one try to line up; a retry starts
    # from the staging pose with a fresh look at the tag. Default of docking_smooth.yaml 3.
    max_retries: 6
distance_angle:
  # As docking/measurement/tf_timeout [s]. Default of distance_angle.yaml 0.2.
  tf_timeout: 2.0
