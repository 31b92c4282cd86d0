# What the docking node decided for one camera frame (thesis figure 3.10 for the thesis's
# controller). header.stamp : stamp of the camera frame it answers.
#
# phase is the controller's state, one of the constants below (string constants take the rest
# of their line, so they carry no comment; test_docking_state_constants checks them against
# the cores' own). The thesis's (autocharge.docking.two_phase):
#   waiting  : no tag seen yet
#   phase1   : |angle| > max_angle, steering towards desired_orientation
#   phase2   : |angle| <= max_angle, straight in with the orientation kept in tolerance
#   docked   : distance < d_min, stopped at the docking point
#   tag_lost : tag not seen for tag_timeout, stopped
# the smooth controller's (autocharge.docking.smooth): searching, staging, approach, retry,
# docked; the undocking's (autocharge.docking.undocking): initial_perception, undocking,
# waiting_for_charge_end, undocked; both dockings (autocharge.docking.types):
# waiting_for_charge, charging, failed. The final one (docked, charging, undocked, failed)
# stays while no new goal runs; idle (autocharge.docking.server): before any goal and after a
# cancel.
string WAITING=waiting
string PHASE1=phase1
string PHASE2=phase2
string DOCKED=docked
string TAG_LOST=tag_lost
string SEARCHING=searching
string STAGING=staging
string APPROACH=approach
string RETRY=retry
string WAITING_FOR_CHARGE=waiting_for_charge
string CHARGING=charging
string FAILED=failed
string INITIAL_PERCEPTION=initial_perception
string UNDOCKING=undocking
string WAITING_FOR_CHARGE_END=waiting_for_charge_end
string UNDOCKED=undocked
string IDLE=idle
Header header
string phase
string error_code             # in phase failed: the failure's code (failed_to_detect_dock, ...)
float64 distance              # [m]   the frame's distance (NaN without the tag)
float64 angle                 # [rad] the frame's angle (theta)
float64 orientation           # [rad] the frame's orientation (epsilon)
float64 desired_orientation   # [rad] signed Phi of phase 1 (thesis 3.2); NaN outside phase 1
float64 linear                # [m/s] commanded linear speed
float64 angular               # [rad/s] commanded angular speed
