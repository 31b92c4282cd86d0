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
# [-] ar_track_alvar's tracking gate; here (no frame-to-frame tracking) the pose-ambiguity gate:
# when the two IPPE solutions differ by more than max_flip_angle, the pose is withheld unless
# (e_best + corner_noise) / (e_other + corner_noise) <= max_track_error. Default 0.4.
max_track_error: 0.4
# cv2.aruco dictionary of the tag. Default DICT_APRILTAG_36h11.
dictionary: DICT_APRILTAG_36h11
# [px] RMS corner reprojection error above which no pose is published. Default 1.5.
max_reprojection_error: 1.5
# [px] corner error floor in the ambiguity ratio (errors below it are noise). Default 0.1.
corner_noise: 0.1
# [rad] the two IPPE solutions closer than this count as one pose (no ambiguity). Default 0.15.
max_flip_angle: 0.15
# [px] shortest tag side below which a pose is only published if the two IPPE solutions agree
# (within max_flip_angle). Default 20.0.
min_side: 20.0
# also publish ambiguous poses (position good, rotation possibly mirrored), flagged with
# confidence 0; for consumers that use only the tag's position. Default false.
publish_ambiguous: false
# [s] how long to wait for tf image frame -> output_frame at the image stamp. Default 0.1.
tf_timeout: 0.1
