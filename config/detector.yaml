# tag_detector node: camera images -> ar_pose_marker (ar_track_alvar's individualMarkersNoKinect
# interface, thesis 4.2.1). The first five keys are ar_track_alvar's, in its units.

# [cm] edge of the tag's black square (ar_track_alvar's unit). Default 15.0.
marker_size: 15.0
# frame the published poses are expressed in (looked up in tf at the image stamp); empty = the
# image's own frame (e.g. camera_link_optical). Default "".
output_frame: ""
# [Hz] highest processing rate: a frame whose stamp is closer than 0.95 / max_frequency to the
# last processed one is dropped. Default 30.0.
max_frequency: 30.0
# [-] ar_track_alvar's decode-quality gate for a new marker; here cv2.aruco's
# maxErroneousBitsInBorderRate: the fraction of the marker's cells that may read wrong in its
# black border. Default 0.35 (ar_track_alvar uses 0.08, which costs range here).
max_new_marker_error: 0.35
# [-] ar_track_alvar's tracking gate: the previous confident pose of a tag is used to tell its
# orientation from the mirror one only while the tag moved less than this fraction of its range
# (0.2 = 20 cm at 1 m) since. Default 0.2.
max_track_error: 0.2
# cv2.aruco dictionary of the tag. Default DICT_APRILTAG_36h11.
dictionary: DICT_APRILTAG_36h11
# corners: edge_lines (lines fitted to the black border's edges, intersected: unbiased) or
# subpix (cv2.aruco's CORNER_REFINE_SUBPIX: corners sit inward, range about 0.8 % long).
# Default edge_lines.
corner_refinement: edge_lines
# [px] RMS corner reprojection error above which no pose is published. Default 1.5.
max_reprojection_error: 1.5
# [-] ... or, if larger, this share of the tag's edge length in the image (3 % of a 330 px edge
# at 0.25 m = 10 px): a lens whose fx/fy is 1 % off camera_info's fits no pose within 1.5 px
# near the dock (5 px at 0.25 m) but does within a share of the edge. The price: a corner
# broken by about 15 % of a far tag's edge passes as an ambiguous pose. 0 = the px gate alone.
# sim_docking.launch sets 0.03 wherever camera_info is not the lens. Default 0.0.
max_reprojection_ratio: 0.0
# [px] corner noise floor (print, lens model) added to the edge fits' own scatter when the two
# pose solutions are weighed and in the covariance. Default 0.05.
corner_noise: 0.05
# true: the tag's tilt to the camera (yaw about its vertical axis, pitch about its horizontal
# one) is taken from the ratios of its opposite edges' image lengths (the ratios of their
# depths), not from IPPE, which reads an fx/fy error of under 1 % as a mirror pair of tilts of
# several degrees near the tag (an ambiguous pose); roll and position stay IPPE's.
# sim_docking.launch sets it wherever camera_info is not the lens (every reality profile but
# ideal). Default false.
tilt_from_edges: false
# [rad] the two IPPE pose solutions closer than this count as one pose. Default 0.15.
max_flip_angle: 0.15
# [-] posterior probability of the orientation (against the mirror pose) from which a pose is
# published as confident (confidence > 0, on tf). Default 0.999.
min_probability: 0.999
# [rad] spread of the orientation predicted from the tag's previous confident pose. Default 0.1.
track_sigma: 0.1
# [s] a previous pose older than this is not used. Default 0.5.
max_track_age: 0.5
# fixed frame (e.g. odom) whose tf gives the camera's motion between frames, to carry the
# previous pose along; empty = the camera counts as still between frames. Default "".
odom_frame: ""
# publish every decoded tag, also those whose orientation is not trusted (confidence 0: position
# good, rotation possibly mirrored; never on tf), as ar_track_alvar does. Default true.
publish_ambiguous: true
# [s] how long to wait for tf image frame -> output_frame (and odom_frame) at the image stamp.
# Default 0.1.
tf_timeout: 0.1
