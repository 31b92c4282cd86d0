"""bagplot: series out of a ROS 1 bag the test writes itself (rosbags Writer), no ROS master."""
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from autocharge import geometry
from autocharge.analysis import bagplot, bagread
from autocharge.docking.database import Dock

POSITION_TOL = 1e-6  # [m] float64 through the bag and back, plus one rigid-transform chain
ANGLE_TOL = 1e-9     # [rad]
TIME_TOL = 1e-6      # [s] nanosecond stamps converted to float seconds
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

MSG_DIR = Path(__file__).resolve().parents[2] / "msg"
ODOM, TWIST = "nav_msgs/msg/Odometry", "geometry_msgs/msg/Twist"
DA, DS, MARKERS = ("autocharge/msg/DistanceAngle", "autocharge/msg/DockingState",
                   "autocharge/msg/AlvarMarkers")


def make_store():
    """Noetic's standard types plus the package's messages parsed from msg/*.msg."""
    store = get_typestore(Stores.ROS1_NOETIC)
    types = {}
    for f in sorted(MSG_DIR.glob("*.msg")):
        types.update(get_types_from_msg(f.read_text(), "autocharge/msg/" + f.stem))
    store.register(types)
    return store


class Bag:
    """ROS 1 bag writer with message builders for the topics bagplot reads."""

    def __init__(self, path):
        self.store = make_store()
        self.T = self.store.types
        self.writer = Writer(path)
        self.writer.open()
        self.conns = {}

    def close(self):
        self.writer.close()

    def write(self, topic, msgtype, msg, t):
        if topic not in self.conns:
            self.conns[topic] = self.writer.add_connection(topic, msgtype, typestore=self.store)
        self.writer.write(self.conns[topic], int(round(t * 1e9)),
                          self.store.serialize_ros1(msg, msgtype))

    def header(self, stamp, frame=""):
        sec = int(math.floor(stamp))
        return self.T["std_msgs/msg/Header"](
            seq=0, stamp=self.T["builtin_interfaces/msg/Time"](
                sec=sec, nanosec=int(round((stamp - sec) * 1e9))), frame_id=frame)

    def pose(self, position, q):
        T = self.T
        return T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](*position),
                                           orientation=T["geometry_msgs/msg/Quaternion"](*q))

    def odom(self, stamp, x, y, yaw, frame="world", q=None):
        T = self.T
        v0 = T["geometry_msgs/msg/Vector3"](0.0, 0.0, 0.0)
        return T[ODOM](
            header=self.header(stamp, frame), child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](
                pose=self.pose((x, y, 0.0), q or geometry.quaternion_from_yaw(yaw)),
                covariance=np.zeros(36)),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T[TWIST](linear=v0, angular=v0), covariance=np.zeros(36)))

    def twist(self, v, w):
        V = self.T["geometry_msgs/msg/Vector3"]
        return self.T[TWIST](linear=V(v, 0.0, 0.0), angular=V(0.0, 0.0, w))

    def distance_angle(self, stamp, d, a, o):
        return self.T[DA](header=self.header(stamp, "camera_link"), distance=d, angle=a,
                          orientation=o)

    def docking_state(self, stamp, phase, d=0.0, a=0.0, o=0.0, v=0.0, w=0.0):
        return self.T[DS](header=self.header(stamp), phase=phase, error_code="", distance=d, angle=a,
                          orientation=o, desired_orientation=math.nan, linear=v, angular=w)

    def markers(self, stamp, items):
        """items: [(id, position [m], quaternion (x, y, z, w))] of tags in the camera frame."""
        T = self.T
        ms = [T["autocharge/msg/AlvarMarker"](
            header=self.header(stamp, "camera_link"), id=i, confidence=0,
            pose=T["geometry_msgs/msg/PoseStamped"](header=self.header(stamp, "camera_link"),
                                                     pose=self.pose(p, q)))
            for i, p, q in items]
        return T[MARKERS](header=self.header(stamp, "camera_link"), markers=ms)


# The synthetic run's station: config/docks.yaml's default pose, carrying tag 7. Its tag by hand
# (ar_track_alvar's tag frame: z out of the face, into the room at -x; x to the right seen from
# the front, i.e. world -y; y up; columns the tag's x, y, z), centre 0.12 m above the floor
# (urdf/station.urdf) on the face at x = -0.04.
DOCKS = {"station": Dock(id="station", tag_id=7, x=-0.04, y=0.0, yaw=math.pi)}
R_WORLD_TAG = np.array([[0.0, 0.0, -1.0],
                        [-1.0, 0.0, 0.0],
                        [0.0, 1.0, 0.0]])
TAG_XY = (-0.04, 0.0)  # [m]
T_WORLD_TAG = np.eye(4)
T_WORLD_TAG[:3, :3] = R_WORLD_TAG
T_WORLD_TAG[:3, 3] = (TAG_XY[0], TAG_XY[1], 0.12)  # tag centre in world
CAMERA_OFFSET = (0.10, 0.02)  # [m] camera in base_link of the synthetic run


def tag_in_camera(x, y, yaw, offset=CAMERA_OFFSET, optical=False):
    """Tag pose (position, quaternion) in the camera frame of a robot at (x, y, yaw)."""
    t_world_cam = geometry.planar_transform(x, y, yaw) @ geometry.transform(
        (offset[0], offset[1], 0.1), (0.0, 0.0, 0.0, 1.0))
    if optical:  # optical frame: z forward, x right, y down
        t_world_cam = t_world_cam @ geometry.transform(
            (0, 0, 0), geometry.quaternion_from_euler(-math.pi / 2, 0.0, -math.pi / 2))
    return geometry.transform_parts(geometry.invert(t_world_cam) @ T_WORLD_TAG)


# Synthetic run: 10 Hz for 10 s from (-2, -0.5) heading 0.3 rad towards (-0.3, 0).
RUN_T = np.arange(0.0, 10.0, 0.1) + 100.0  # [s] stamps (a sim clock not starting at 0)
RUN_X = np.linspace(-2.0, -0.3, len(RUN_T))
RUN_Y = np.linspace(-0.5, 0.0, len(RUN_T))
RUN_YAW = np.linspace(0.3, 0.0, len(RUN_T))
RUN_D = np.hypot(RUN_X, RUN_Y)  # stand-in for the distance
PHASE1_END, PHASE2_END = 104.0, 109.0  # [s]
DA_DELAY, CMD_DELAY = 0.01, 0.05       # [s] receive delays after the camera stamp


def linear_of(d):
    return 0.03 + 0.04 * d  # [m/s] any function of d: shows the pairing is right


def write_run(path, topics=("truth", "odom", "cmd_vel", "distance_angle", "docking_state",
                            "markers")):
    bag = Bag(str(path))
    for t, x, y, yaw, d in zip(RUN_T, RUN_X, RUN_Y, RUN_YAW, RUN_D):
        phase = "phase1" if t < PHASE1_END else ("phase2" if t < PHASE2_END else "docked")
        if "truth" in topics:
            bag.write("/ground_truth/odom", ODOM, bag.odom(t, x, y, yaw), t)
        if "odom" in topics:  # odom frame: starts at 0, same motion
            c, s = math.cos(-RUN_YAW[0]), math.sin(-RUN_YAW[0])
            dx, dy = x - RUN_X[0], y - RUN_Y[0]
            bag.write("/robot/odom", ODOM, bag.odom(t, c * dx - s * dy, s * dx + c * dy,
                                                    yaw - RUN_YAW[0], "odom"), t)
        if "markers" in topics:
            p, q = tag_in_camera(x, y, yaw, optical=True)
            bag.write("/robot/ar_pose_marker", MARKERS, bag.markers(t, [(7, p, q)]), t + 0.03)
        if "distance_angle" in topics:
            bag.write("/robot/distance_angle", DA, bag.distance_angle(t, d, y, yaw), t + DA_DELAY)
        if "docking_state" in topics:
            bag.write("/robot/docking_state", DS,
                      bag.docking_state(t, phase, d, y, yaw, linear_of(d), -yaw), t + CMD_DELAY)
        if "cmd_vel" in topics:
            bag.write("/robot/cmd_vel", TWIST, bag.twist(linear_of(d), -yaw), t + CMD_DELAY)
    bag.close()
    return path


@pytest.fixture(scope="module")
def run_bag(tmp_path_factory):
    return write_run(tmp_path_factory.mktemp("bags") / "run.bag")


# --- topic selection ----------------------------------------------------------------------

def test_topic_matches_by_namespace_suffix():
    assert bagread.topic_matches("/odom", "odom")
    assert bagread.topic_matches("/robot/odom", "odom")
    assert bagread.topic_matches("robot/odom", "odom")
    assert bagread.topic_matches("/ground_truth/odom", "ground_truth/odom")
    assert not bagread.topic_matches("/my_odom", "odom")
    assert not bagread.topic_matches("/odom/raw", "odom")


def test_select_topics_prefers_the_longest_suffix_then_the_least_namespaced():
    chosen, notes = bagread.select_topics({
        "/ground_truth/odom": ODOM, "/robot/odom": ODOM, "/odom": ODOM, "/my_odom": ODOM,
        "/cmd_vel": "geometry_msgs/msg/TwistStamped", "/robot/cmd_vel": TWIST,
        "/robot/docking_state": DS, "/ar_pose_marker": "ar_track_alvar_msgs/msg/AlvarMarkers"})
    assert chosen == {"truth": "/ground_truth/odom", "odom": "/odom",
                      "cmd_vel": "/robot/cmd_vel", "docking_state": "/robot/docking_state",
                      "markers": "/ar_pose_marker"}
    assert notes == ["odom: using /odom, ignoring /robot/odom"]


# --- reading ------------------------------------------------------------------------------

def test_read_bag_values_times_and_bad_rows(tmp_path):
    bag = Bag(str(tmp_path / "small.bag"))
    bag.write("/ground_truth/odom", ODOM, bag.odom(5.5, 1.0, 2.0, math.pi / 2), 6.0)
    bag.write("/ground_truth/odom", ODOM, bag.odom(5.0, 0.5, 1.0, -3.0), 5.25)  # out of order
    bag.write("/ground_truth/odom", ODOM, bag.odom(5.6, math.nan, 2.0, 0.0), 6.1)
    bag.write("/ground_truth/odom", ODOM, bag.odom(5.7, 1.0, 2.0, 0.0, q=(0, 0, 0, 0)), 6.2)
    bag.write("/ns/cmd_vel", TWIST, bag.twist(0.1, -0.2), 6.05)
    bag.write("/ns/docking_state", DS, bag.docking_state(5.5, "tag_lost", d=math.nan), 6.06)
    q = geometry.quaternion_from_yaw(0.25)
    bag.write("/ns/ar_pose_marker", MARKERS,
              bag.markers(5.5, [(3, (1.0, 0.1, 0.2), q), (4, (2.0, 0.0, 0.0), (0, 0, 0, 2.0))]),
              6.07)
    bag.close()
    data = bagread.read_bag(str(tmp_path / "small.bag"))

    truth = data.get("truth")
    assert truth.topic == "/ground_truth/odom"
    assert len(truth) == 2  # the NaN position and the zero quaternion are dropped
    np.testing.assert_allclose(truth["t"], [5.25, 6.0], atol=TIME_TOL)
    np.testing.assert_allclose(truth["stamp"], [5.0, 5.5], atol=TIME_TOL)
    np.testing.assert_allclose(truth["x"], [0.5, 1.0], atol=POSITION_TOL)
    np.testing.assert_allclose(truth["yaw"], [-3.0, math.pi / 2], atol=ANGLE_TOL)
    assert any("2 sample(s) dropped" in n for n in data.notes)

    cmd = data.get("cmd_vel")
    assert (cmd["linear"][0], cmd["angular"][0]) == (0.1, -0.2)
    assert math.isnan(cmd["stamp"][0])  # Twist has no header

    ds = data.get("docking_state")
    assert list(ds["phase"]) == ["tag_lost"] and math.isnan(ds["distance"][0])  # kept

    m = data.get("markers")
    assert list(m["id"]) == [3.0, 4.0]  # one row per marker
    np.testing.assert_allclose([m["x"][0], m["y"][0], m["z"][0]], [1.0, 0.1, 0.2],
                               atol=POSITION_TOL)
    np.testing.assert_allclose([m["qz"][0], m["qw"][0]], [q[2], q[3]], atol=ANGLE_TOL)
    assert m["qw"][1] == pytest.approx(1.0)  # normalised
    assert data.get("odom") is None and data.get("distance_angle") is None
    assert data.start_time() == pytest.approx(5.25, abs=TIME_TOL)


def test_read_bag_errors(tmp_path):
    with pytest.raises(bagread.BagError):
        bagread.read_bag(str(tmp_path / "missing.bag"))
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"not a bag at all\n" * 10)
    with pytest.raises(bagread.BagError):
        bagread.read_bag(str(junk))


# --- time matching ------------------------------------------------------------------------

def test_match_by_time_takes_the_latest_not_too_old():
    idx = bagread.match_by_time([-0.5, 0.0, 0.5, 1.2, 2.6, 5.0], [0.0, 1.0, 2.0], max_age=0.5)
    assert list(idx) == [-1, 0, 0, 1, -1, -1]


def test_interpolate_inside_range_and_gaps_only():
    out = bagread.interpolate([0.5, 1.5, 3.0, 4.0, -1.0, 5.0, 0.0], [0.0, 1.0, 2.0, 4.0],
                              [0.0, 10.0, 20.0, 40.0], max_gap=1.5)
    np.testing.assert_allclose(out[:2], [5.0, 15.0])
    assert math.isnan(out[2])  # 2 s gap between 2 and 4
    assert out[3] == 40.0 and out[6] == 0.0  # exactly on samples, even next to a gap
    assert math.isnan(out[4]) and math.isnan(out[5])


def test_phase_switches():
    t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    phases = ["waiting", "phase1", "phase1", "phase2", "phase2", "docked"]
    assert bagread.phase_switches(t, phases) == [(0.0, "waiting"), (1.0, "phase1"),
                                                 (3.0, "phase2"), (5.0, "docked")]
    assert bagread.phase_switches([], []) == []


# --- geometry -----------------------------------------------------------------------------

def test_the_tag_in_world_from_the_dock_and_the_station_urdf():
    assert bagplot.tag_in_world(DOCKS["station"]) == pytest.approx(T_WORLD_TAG, abs=POSITION_TOL)
    # a station at (1, 2) facing +y (yaw pi/2): tag z (out of the face) = world +y, tag x (the
    # right of a viewer who faces the tag, looking along -y) = world -x, centre at (1, 2, 0.12)
    t = bagplot.tag_in_world(Dock(id="b", x=1.0, y=2.0, yaw=math.pi / 2))
    assert t[:3, 3] == pytest.approx((1.0, 2.0, 0.12), abs=POSITION_TOL)
    assert t[:3, 2] == pytest.approx((0.0, 1.0, 0.0), abs=POSITION_TOL)
    assert t[:3, 0] == pytest.approx((-1.0, 0.0, 0.0), abs=POSITION_TOL)


def test_camera_position_from_a_hand_computed_marker():
    # Camera (body frame, yaw 0) 1 m in front of the tag centre and 0.2 m to its left (world
    # +y), 0.1 m lower. The tag is then at (1, -0.2, -0.1) in the camera frame, rotated like
    # R_WORLD_TAG, and the camera at world (tag_x - 1, 0.2).
    q = geometry.matrix_to_quaternion(R_WORLD_TAG)
    x, y = bagplot.camera_xy_from_marker((1.0, -0.2, -0.1), q, T_WORLD_TAG)
    assert (x, y) == (pytest.approx(TAG_XY[0] - 1.0, abs=POSITION_TOL),
                      pytest.approx(0.2, abs=POSITION_TOL))


@pytest.mark.parametrize("optical", [False, True])
def test_camera_position_does_not_depend_on_the_camera_axes(optical):
    p, q = tag_in_camera(-1.5, 0.4, -0.6, offset=(0.0, 0.0), optical=optical)
    x, y = bagplot.camera_xy_from_marker(p, q, T_WORLD_TAG)
    assert (x, y) == (pytest.approx(-1.5, abs=POSITION_TOL), pytest.approx(0.4, abs=POSITION_TOL))


def test_offset_points_and_align_planar():
    x, y = bagplot.offset_points(np.array([1.0]), np.array([2.0]), np.array([math.pi / 2]),
                                 0.1, 0.02)
    assert (x[0], y[0]) == (pytest.approx(0.98), pytest.approx(2.1))
    # odom: 1 m along its x axis from 0; truth starts at (-2, -0.5) facing +y
    ax, ay, ayaw = bagplot.align_planar(np.array([0.0, 1.0]), np.array([0.0, 0.0]),
                                        np.array([0.0, 0.1]), (-2.0, -0.5, math.pi / 2))
    np.testing.assert_allclose(ax, [-2.0, -2.0], atol=POSITION_TOL)
    np.testing.assert_allclose(ay, [-0.5, 0.5], atol=POSITION_TOL)
    np.testing.assert_allclose(ayaw, [math.pi / 2, math.pi / 2 + 0.1], atol=ANGLE_TOL)


# --- whole run ----------------------------------------------------------------------------

def test_speeds_are_paired_with_the_distance_they_answer(run_bag):
    data = bagread.read_bag(str(run_bag))
    d, v, w, phases = bagplot.speeds_against_distance(data)
    assert len(d) == len(RUN_T)
    np.testing.assert_allclose(v, linear_of(d), atol=1e-12)
    np.testing.assert_allclose(d, RUN_D, atol=1e-12)
    assert list(phases[:3]) == ["phase1"] * 3 and phases[-1] == "docked"
    # too strict an age: nothing pairs (cmd_vel arrives CMD_DELAY - DA_DELAY later)
    d2, _, _, _ = bagplot.speeds_against_distance(data, max_age=0.01)
    assert len(d2) == 0


def test_phase_switches_of_the_run(run_bag):
    ds = bagread.read_bag(str(run_bag)).get("docking_state")
    sw = bagread.phase_switches(ds["t"], ds["phase"])
    assert [p for _, p in sw] == ["phase1", "phase2", "docked"]
    np.testing.assert_allclose([t for t, _ in sw], [100.0 + CMD_DELAY, PHASE1_END + CMD_DELAY,
                                                    PHASE2_END + CMD_DELAY], atol=TIME_TOL)


def test_detector_against_truth(run_bag):
    data = bagread.read_bag(str(run_bag))
    t, det, tru = bagplot.detector_against_truth(data, CAMERA_OFFSET, DOCKS)
    assert len(t) == len(RUN_T)
    # matched on header stamps, so the 0.03 s receive delay of the markers does not show
    np.testing.assert_allclose(det, tru, atol=POSITION_TOL)
    _, det0, tru0 = bagplot.detector_against_truth(data, (0.0, 0.0), DOCKS)
    err = np.hypot(*(det0 - tru0).T)
    np.testing.assert_allclose(err, math.hypot(*CAMERA_OFFSET), atol=POSITION_TOL)


def test_main_writes_every_figure(run_bag, tmp_path, capsys):
    out = tmp_path / "plots"
    docks = tmp_path / "docks.yaml"
    docks.write_text("docks:\n  station:\n    tag_id: 7\n")  # the default pose, tag 7
    assert bagplot.main([str(run_bag), "--out", str(out), "--camera-offset", "0.1", "0.02",
                         "--docks", str(docks)]) == 0
    for name in ("path.png", "speeds.png", "distance_angle.png", "detector.png"):
        data = (out / name).read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 10000, name
    assert "skipped" not in capsys.readouterr().out


def test_the_detector_check_needs_a_dock_with_the_markers_tag(run_bag, tmp_path, capsys):
    # the package's database has tag 0 only: the run's tag 7 is no station's
    assert bagplot.detector_against_truth(bagread.read_bag(str(run_bag))) is None
    assert bagplot.main([str(run_bag), "--out", str(tmp_path / "p")]) == 0
    assert "detector.png skipped" in capsys.readouterr().out


def test_main_skips_figures_without_their_topics(tmp_path, capsys):
    bag = write_run(tmp_path / "state_only.bag", topics=("docking_state",))
    assert bagplot.main([str(bag)]) == 0  # distance_angle.png from docking_state's values
    out = capsys.readouterr().out
    assert (tmp_path / "state_only_plots" / "distance_angle.png").is_file()
    for name in ("path.png", "speeds.png", "detector.png"):
        assert name + " skipped" in out
        assert not (tmp_path / "state_only_plots" / name).exists()

    bag = write_run(tmp_path / "cmd_only.bag", topics=("cmd_vel",))
    assert bagplot.main([str(bag), "--out", str(tmp_path / "none")]) == 1
    assert capsys.readouterr().out.count("skipped") == 4


def test_main_odom_only_path(tmp_path):
    bag = write_run(tmp_path / "odom_only.bag", topics=("odom",))
    assert bagplot.main([str(bag), "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "path.png").is_file()


def test_main_bad_bag(tmp_path, capsys):
    assert bagplot.main([str(tmp_path / "missing.bag")]) == 2
    assert "cannot read bag" in capsys.readouterr().err
