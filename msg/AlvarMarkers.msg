# Same fields as ar_track_alvar_msgs/AlvarMarkers.
Header header
AlvarMarker[] markers
