# Same fields as ar_track_alvar_msgs/AlvarMarker, so consumers written for ar_track_alvar work
# by changing only the package name.
Header header
uint32 id
uint32 confidence
geometry_msgs/PoseStamped pose
