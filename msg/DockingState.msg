# What the docking node decided for one camera frame (thesis figure 3.10 for the thesis's
# controller). header.stamp : stamp of the camera frame it answers.
#
# phase is the controller's state. The thesis's (string constants take the rest of their line,
# so they carry no comment):
#   waiting  : no tag seen yet
#   phase1   : |angle| > max_angle, steering towards desired_orientation
#   phase2   : |angle| <= max_angle, straight in with the orientation kept in tolerance
#   docked   : distance < d_min, stopped at the docking point
#   tag_lost : tag not seen for tag_timeout, stopped
# the smooth controller's (autocharge.docking.smooth): searching, staging, approach, retry,
# docked; the undocking's (autocharge.docking.undocking): initial_perception, undocking,
# waiting_for_charge_end, undocked; both: waiting_for_charge, charging, failed. The final one
# (docked, charging, undocked, failed) stays while no new goal runs; idle: before any goal and
# after a cancel.
string WAITING=waiting
string PHASE1=phase1
string PHASE2=phase2
string DOCKED=docked
string TAG_LOST=tag_lost
Header header
string phase
float64 distance              # [m]   the frame's distance (NaN without the tag)
float64 angle                 # [rad] the frame's angle (theta)
float64 orientation           # [rad] the frame's orientation (epsilon)
float64 desired_orientation   # [rad] signed Phi of phase 1 (thesis 3.2); NaN outside phase 1
float64 linear                # [m/s] commanded linear speed
float64 angular               # [rad/s] commanded angular speed
