# odometry node (thesis 5.4.2). The wheel dimensions (wheel_radius [m], wheel_separation [m],
# ticks_per_revolution [ticks/rev]) come from config/robot.yaml.

# Longest interval between two wheel_encoder messages that still gives a speed [s]. After a
# longer gap the message's ticks still move the pose, but no speed is computed from it.
# Default 0.5 (the firmware publishes every 0.1 s).
max_interval: 0.5
# Period over which the firmware counts the ticks of one wheel_encoder message [s]: speeds are
# ticks / tick_period. 0 divides by the actual arrival interval instead, which a busy host's
# jitter (messages bunched a few ms apart) turns into speed spikes. Default 0.1 (the firmware's
# ENCODER_PERIOD_MS).
tick_period: 0.1
# Largest tick count per wheel accepted in one message [ticks]; larger counts are reading
# errors and are rejected with a warning. Default 100 (2.5 wheel turns in one 0.1 s period).
max_ticks: 100
# Variance of a wheel's travelled distance per metre it travels [m^2/m] (slip, floor): the
# pose covariance model. Default 0.001 (about 3 cm standard deviation per metre).
slip_variance: 0.001
# Frame of the integrated pose (header.frame_id of odom). Default odom.
odom_frame: odom
# Frame the odometry moves (child_frame_id of odom): REP 120's base_footprint, the root of
# urdf/robot.urdf (base_link projected onto the floor). Default base_footprint.
base_frame: base_footprint
# Broadcast tf odom_frame -> base_frame (false when another node, e.g. a filter, does it).
# Default true.
publish_tf: true
