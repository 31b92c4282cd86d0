# docking node, `controller: smooth` (autocharge.docking.smooth; docs/docking_controller.md):
# the smooth control law of Park and Kuipers 2011 to the docking pose, a staging pose on the
# tag's perpendicular line, the station pose filtered in odom, retries and typed failures.
# Keys are the fields of SmoothDockingConfig, loaded under the docking node's smooth/ namespace.
# The station's geometry is not here: distance_min, staging_distance and tag_half_width come
# from the goal's dock in the dock database (config/docks.yaml). Values tuned in the kinematic loop
# (tools/tune_docking.py) for a 0.15 m tag, 60 deg camera, starts 0.6-3.5 m.

# camera_x [m] (camera_link ahead of base_link) is read from the robot_description URDF; set
# here it would override it, with a warning.

# --- smooth control law (names as Nav2's graceful controller) ---
# [-] k_phi (k1): convergence of the target heading onto the line of sight. Default 3.0.
k_phi: 3.0
# [-] k_delta (k2): gain steering the robot's heading to the law's virtual heading. Default 2.0.
k_delta: 2.0
# [-] beta: slow-down with curvature, v = v_max / (1 + beta |kappa|^lambda). Default 0.4.
beta: 0.4
# [-] lambda of that slow-down. Default 2.0.
lam: 2.0
# [m] within this of the law's target, v <= v_max r / slowdown_radius. Default 0.25.
slowdown_radius: 0.25
# [m] the final approach's target lies this far beyond the docking point (towards the tag), so
# the law's singular end lies beyond the docking point. Default 0.25.
target_projection: 0.25
# [m] ... and at most max(lookahead, lookahead_ratio * distance to it) ahead of base_link along
# the line, so the robot converges onto the line well before the end. Default 0.3.
lookahead: 0.3
# [-] see lookahead. Default 0.5.
lookahead_ratio: 0.5
# [m/s] largest linear speed. Default 0.15.
v_max: 0.15
# [m/s] smallest linear speed of the law (the curvature limit may cut below it). Default 0.02.
v_min: 0.02
# [rad/s] largest angular speed. Default 0.5.
w_max: 0.5
# [1/s] final approach: v <= approach_gain * distance left to the docking point. Default 1.0.
approach_gain: 1.0
# [m/s] final approach: the speed over the last millimetres. Default 0.01.
v_creep: 0.01
# [m] over the last align_distance only the heading is steered (to face the tag). Default 0.05.
align_distance: 0.05
# [1/s] there w = -align_gain * heading error. Default 2.0.
align_gain: 2.0

# --- camera field of view, kept while the tag is needed ---
# [rad] horizontal field of view of the camera (60 deg). Default 1.0472.
horizontal_fov: 1.0472
# [rad] the tag picture's edge stays this far inside the image. Default 0.07.
fov_margin: 0.07
# [s] look-ahead of the field-of-view constraint on the angular speed. Default 0.3.
fov_horizon: 0.3

# --- tolerances, retries ---
# [m] |camera off the perpendicular line| accepted at the docking point (estimated). Default 0.004.
lateral_tolerance: 0.004
# [rad] |heading error| accepted at the docking point (estimated). Default 0.014.
heading_tolerance: 0.014
# [s] how often the approach's end error is predicted again. Default 1.0.
replan_period: 1.0
# [-] an approach starts only when its predicted end errors are within this share of the
# tolerances (an approach under way goes on while within the whole tolerance). Default 0.5.
plan_share: 0.5
# [-] an approach under way goes on while its predicted end errors are within this share of
# the tolerances (a real camera's estimate moves as the tag grows nearer; the docked end is
# judged at the whole tolerance, then by the charger). Default 3.0.
approach_share: 3.0
# [-] how many times the robot backs off to the staging pose and approaches again. Default 3.
max_retries: 3

# --- perception ---
# [-] weight of a new tag measurement in the filtered station pose, (0, 1]. Default 0.3.
filter_coef: 0.3
# [s] a gap between tag measurements longer than this restarts the station estimate. Default 2.0.
filter_timeout: 2.0
# [-] tag measurements taken (standing still) before the first plan. Default 3.
initial_measurements: 3
# [s] the tag expected in view but not seen this long: failed_to_detect_dock. Default 1.5.
tag_timeout: 1.5
# [m] with the camera this close to the docking point the tag is not needed (odometry carries
# the estimate). Default 0.10.
blind_distance: 0.10

# --- search and limits ---
# [s] stand still this long for a first frame before searching. Default 0.5.
search_delay: 0.5
# [rad/s] rotation in place while searching for the tag (+ = counterclockwise). Default 0.4.
search_speed: 0.4
# [rad] largest angle turned while searching, then failed_to_detect_dock. Default 6.2832.
search_angle: 6.2832
# [s] longest search, then failed_to_detect_dock. Default 30.0.
search_timeout: 30.0
# [s] the whole docking, from the first update, then timeout. Default 120.0.
time_limit: 120.0
# [s] docked but not charging for this long: the pad search (or, without one, a retry; then
# failed_to_charge). Default 5.0.
wait_charge_timeout: 5.0

# --- the charger as feedback (autocharge.docking.pad_search) ---
# Arrived while the charger charges is a success, whatever the controller's own end-error
# estimate. Arrived but not charging: back off and dock again at the docking point moved by
# the next cell of a grid of step d = pad_search_step around it, sideways up to pad_search_max
# and along the dock's axis up to pad_search_along_max, ring by ring (the 4 neighbours at d,
# along first, then the diagonals, then 2d, ...), while the time left (time_limit) fits a cell.
# [m] step of the searched offsets of the docking point, both axes; 0 = no search. At most
# 28 mm, so that the cells of a 20 mm pad overlap; 120 s fit about 8 cells of some 10 s after
# the first docking, so 24 mm (with the maxima 30 mm: the 3 x 3 grid) reaches the farthest
# (44 mm beside or along). Default 0.024.
pad_search_step: 0.024
# [m] largest lateral offset searched; beyond about 27 mm a 0.15 m tag leaves the 60 deg image
# at the 0.25 m docking distance. Default 0.03.
pad_search_max: 0.03
# [m] largest offset along the dock's axis searched (nearer to and farther from the tag: a lens
# or focal length the camera_info lacks misjudges the distance); 0 = sideways only. The nearest
# docking distance, distance_min - this, must still fit the tag picture into the image (checked;
# about 0.19 m here), far from touching the station. Default 0.03.
pad_search_along_max: 0.03
# [m] back off this far beyond the docking pose (in reverse, never towards the station) before
# docking again at the next offset; farther while the approach is not predicted to succeed.
# Default 0.15.
pad_search_backoff: 0.15
# [s] arrived at a searched offset, or out of tolerance, and not charging this long: the next
# offset (a cell's time: this wait and the back-off and approach, as predicted or measured).
# Default 2.0.
pad_search_wait: 2.0
