# docking node: the two-phase algorithm (thesis 3.2, 4.2.2). Names follow the thesis's symbols.
# Values were set in the pybullet simulation (a 0.15 m tag, 60 deg camera, 2-3 m starts).

# d_min [m]: docking distance, camera to tag. Below it the robot stops (docked). Default 0.25.
distance_min: 0.25
# d_max [m]: distance at which the speeds reach V_max and the full twist; the distance ratio
# d/d_max is clamped to [0, 1]. Default 3.0.
distance_max: 3.0
# V_min [m/s]: linear speed at distance 0 (the slowest the robot still moves). Default 0.03.
v_min: 0.03
# V_max [m/s]: linear speed at d >= d_max. Default 0.15.
v_max: 0.15
# Phi_min [rad]: phase-1 desired orientation at distance 0 and angle 0. Default 0.10.
phi_min: 0.10
# Phi_max [rad]: phase-1 desired orientation at d_max (plus the angle term). Default 0.45.
phi_max: 0.45
# Phi_ang [rad/rad]: growth of the desired orientation with |angle|. Default 0.5.
phi_ang: 0.5
# twist_max [rad/s]: phase-1 angular speed at d >= d_max (scaled by d/d_max). Default 0.5.
twist_max: 0.5
# maxangle [rad]: |angle| at or below which phase 2 runs. Default 0.03.
max_angle: 0.03
# epsilon_min [rad]: phase-2 tolerance on |orientation|. Default 0.02.
orientation_tolerance: 0.02
# maxtwist2 [rad/s]: phase-2 angular speed at d >= d_max (scaled by d/d_max). Default 0.3.
max_twist2: 0.3
# [s]: no distance_angle input for this long: stop and report tag_lost. Default 1.0.
tag_timeout: 1.0
# [-] id of the station's tag: camera frames without it (ar_pose_marker) are answered by
# holding the last command until tag_timeout. Default 0.
marker_id: 0
# which controller docks: "thesis" (the keys above, autocharge.docking) or "smooth" (the keys
# of config/docking_smooth.yaml, autocharge.smooth_docking; distance_min from this file).
# Default thesis.
controller: thesis
