# Settings for a robot whose world is not its model: the real robot (robot.launch loads this
# after the nodes' own YAMLs) and the simulation under any reality profile but ideal with the
# ideal drive (sim_docking.launch loads it then). docs/reality.md says what each one fixed.
docking:
  measurement:
    # odom (the thesis's: odometry's heading, never corrected), tag (the tag's normal alone:
    # none from an ambiguous pose, far away) or fused (odometry's heading plus an offset that
    # every unambiguous tag normal corrects, weighted by min(1, (1 m / d)^2)): a real robot's
    # odometry drifts in heading (wheels 1 % apart: about 4 deg per metre). Default odom.
    orientation_source: fused
tag_detector:
  # true: the tag's yaw and pitch from its opposite edges' length ratios, which an fx/fy error
  # of camera_info does not change; IPPE reads a 1 % aspect error as a mirror pair of tilts
  # of several degrees near the tag, an ambiguous pose that "fused" cannot use. Default false.
  tilt_from_edges: true
  # [-] reprojection gate as a share of the tag's edge in the image, when above
  # max_reprojection_error [px]: through a lens 1 % off camera_info the near tag fits no pose
  # within 1.5 px (5 px at 0.25 m), and the robot would be blind for its last 15 cm.
  # Default 0.0 (the px gate alone).
  max_reprojection_ratio: 0.03
