# dock_monitor node (simulation only): judges a run from the ground truth.

# frames of the simulated world, the station, the robot and its camera.
world_frame: world
station_frame: station
base_frame: base_link
camera_frame: camera_link
# [m] docking distance camera-to-tag, as the docking node's distance_min. Default 0.25.
distance_min: 0.25
# [s] sim time allowed for one docking. Default 120.
time_limit: 120.0
# [m/s] the run counts as docked once the controller says so and the robot is slower. Default 0.002.
settle_speed: 0.002
# [s] sim time in tag_lost before the run counts as failed. Default 5.0.
tag_lost_limit: 5.0
# [m] farther than this from the tag the robot left the envelope. Default 4.5.
envelope_radius: 4.5
# [m] minimum spacing of the poses in robot_path. Default 0.02.
path_spacing: 0.02
# [-] id of the station's tag, for counting camera frames without it. Default 0.
marker_id: 0
