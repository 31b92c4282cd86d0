# The dock database: every charging station's identity and geometry (autocharge.docking.database). The one
# source of station geometry for the simulation, the docking node, the monitor, the benchmark
# and the plots. Each key under `docks` is a dock id, also the name of its station frame (on the
# floor below the tag centre, x out of the tag's face, z up). Units SI; defaults in brackets.
# The charging pad lies where the robot's charging receiver (charging_link of urdf/robot.urdf,
# read from there) is when its camera is at distance_min; the station's shape (tag height, body)
# is urdf/station.urdf's.
docks:
  station:
    # marker id of the station's tag [0]
    tag_id: 0
    # [m] edge of the tag's black square [0.15]
    tag_size: 0.15
    # cv2.aruco dictionary of the tag [DICT_APRILTAG_36h11]
    tag_dictionary: DICT_APRILTAG_36h11
    # [m] station frame in the world: x, y of the tag face on the floor [-0.04, 0.0]
    x: -0.04
    y: 0.0
    # [rad] world direction of the tag's outward normal [3.14159: facing -x]
    yaw: 3.141592653589793
    # [m] camera-to-tag distance when docked: the docking point [0.25]
    distance_min: 0.25
    # [m] camera-to-tag distance of the staging pose on the tag's perpendicular line [1.0]
    staging_distance: 1.0
    # [m] radius of the floor charging pad [0.05]
    pad_radius: 0.05
