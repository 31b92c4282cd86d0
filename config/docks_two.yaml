# Two charging stations on the same wall, 1 m apart (for the two-station demo and rostest).
# Keys as config/docks.yaml (autocharge.docking.database); units SI.
docks:
  station:
    # marker id of the station's tag [0]
    tag_id: 0
    # [m] station frame in the world [-0.04, 0.0]
    x: -0.04
    y: 0.0
    # [rad] world direction of the tag's outward normal [3.14159: facing -x]
    yaw: 3.141592653589793
  station_b:
    # marker id of the station's tag [0]
    tag_id: 1
    # [m] station frame in the world
    x: -0.04
    y: 1.0
    # [rad] world direction of the tag's outward normal
    yaw: 3.141592653589793
