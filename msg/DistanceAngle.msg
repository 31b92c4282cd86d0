# Planar relation between the robot's camera and the charging-station tag
# (thesis 3.2, figures 3.9 and 4.13; formulas of 4.2.1).
#
# header.stamp    : stamp of the camera frame the values were measured in.
# header.frame_id : frame the tag position was expressed in (the camera body frame).
#
# distance    [m]   camera-to-tag distance in the floor plane, sqrt(x^2 + y^2) (thesis d).
# angle       [rad] bearing of the camera's position from the tag's perpendicular line,
#                   seen from the tag (thesis theta). 0 on the perpendicular line; positive
#                   when the robot, facing the tag, is to the right of that line (the tag's
#                   +x side); negative on its left (thesis figure 4.16: "left side, angle
#                   negative").
# orientation [rad] heading of the robot relative to the direction that faces the tag
#                   squarely (thesis epsilon). 0 when the robot's x axis is anti-parallel
#                   to the tag normal; positive when the robot is turned counterclockwise
#                   (REP 103, seen from above).
Header header
float64 distance
float64 angle
float64 orientation
