# What the docking controller decided for one DistanceAngle input (thesis figure 3.10).
# header.stamp : stamp of the input it answers (the camera frame's stamp).
#
# phase is one of (string constants take the rest of their line, so they carry no comment):
#   waiting  : no tag seen yet
#   phase1   : |angle| > max_angle, steering towards desired_orientation
#   phase2   : |angle| <= max_angle, straight in with the orientation kept in tolerance
#   docked   : distance < d_min, stopped at the docking point
#   tag_lost : tag not seen for tag_timeout, stopped
string WAITING=waiting
string PHASE1=phase1
string PHASE2=phase2
string DOCKED=docked
string TAG_LOST=tag_lost
Header header
string phase
float64 distance              # [m]   input distance
float64 angle                 # [rad] input angle (theta)
float64 orientation           # [rad] input orientation (epsilon)
float64 desired_orientation   # [rad] signed Phi of phase 1 (thesis 3.2); NaN outside phase 1
float64 linear                # [m/s] commanded linear speed
float64 angular               # [rad/s] commanded angular speed
