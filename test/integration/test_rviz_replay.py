"""The offline replay in rviz, looked at: a short simulated run is recorded (sim_docking.launch
record:=true, the camera compressed by default), replayed with launch/replay.launch under a
virtual X display (Xvfb, Mesa's software GL), and a screenshot is taken once the bag has ended.
On it, in the 3D view, the robot model stands where the bag's ground truth ends and the path is
drawn along the bag's robot_path; the camera panel shows the bag's last camera frame; and rviz
printed no tf warning (one clock: no "jump back in time"). rviz stays open after the bag."""
import os
import re
import signal
import subprocess
import time

import cv2
import numpy as np
import pytest
import rosbag
import rosgraph
import yaml
from Xlib import X, display

from autocharge.perception.codec import decompress
from autocharge.bench.masterport import MasterPort
from autocharge.bench.launch import launch_docking

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RVIZ_CONFIG = os.path.join(ROOT, "rviz", "docking.rviz")
START = (-1.2, 0.25, -0.15)   # (x [m], y [m], yaw [rad]) in world: near, moving visibly
TIME_LIMIT = 8.0              # [s] sim time of the recorded run: its path reaches 0.15 m (ROBOT_CLEAR)
#                               beyond the robot model by far (at 5 s: 6 cm, 10 px, and a loaded
#                               rviz drew fewer than the 20 px asserted)
SCREEN = (1280, 900)          # [px] the virtual display (docking.rviz's window is 1200 x 800)
BACKGROUND = (48, 48, 48)     # docking.rviz's background colour
CHASSIS = (38, 76, 178)       # robot.urdf's chassis_blue (0.15 0.3 0.7), unlit from above
PATH = (255, 170, 0)          # docking.rviz's "Robot path" colour
COLOUR_TOL = 12               # [0..255] per channel: rviz draws flat colours, seen from above
BLEND_MIN = 0.3               # [-] least share of a colour over the background that counts
# chassis top behind the camera mast, in base_link [m] (urdf/robot.urdf: box x -0.15..0.05,
# y -0.05..0.05; the camera box at x 0.03..0.05): a margin of 1 cm off each edge
CHASSIS_BOX = (-0.14, -0.03, -0.04, 0.04)  # x min, x max, y min, y max
CHASSIS_SHARE = 0.8           # [-] of that box at the robot's last pose must be chassis blue
ELSEWHERE_SHARE = 0.05        # [-] and at most this much of it at the start pose
PATH_NEAR = 3                 # [px] a path pixel lies this close to the bag's path, and back
PATH_SHARE = 0.9              # [-] of the path's points (and of the path pixels) must match
ROBOT_CLEAR = 0.15            # [m] path points this close to the robot are hidden by its model
IMAGE_MATCH = 0.9             # [-] normalised correlation of the camera panel with the frame
TF_WARNINGS = re.compile(r"jump back in time|TF_OLD_DATA|TF_REPEATED_DATA|TF_NO_FRAME_ID|"
                         r"TF_SELF_TRANSFORM|TF_DENORMALIZED|Clearing TF buffer")
KDL_WARNING = "has an inertia specified in the URDF"  # robot_state_publisher on a URDF root
LISTENERS = (("/tf", "/rviz"), ("/tf_static", "/rviz"), ("/robot_path", "/rviz"),
             ("/camera/image_raw", "/rviz"), ("/camera/image_raw/compressed", "/image_decompressor"))
WAIT = 90.0                   # [s] wall clock for rviz to come up, and for the bag to end
SETTLE = 1.5                  # [s] wall clock between two screenshots of a settled 3D view
SETTLED = 2                   # [-] equal pairs in a row that make a view settled (rviz on
#                               software GL lags the bag on a loaded machine: after a fixed 2 s
#                               it had drawn 12 px of the path beside stress-ng)


def wait_for(what, test, timeout=WAIT, period=0.2):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if test():
            return
        time.sleep(period)
    raise AssertionError("timed out waiting for %s" % what)


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    top = tmp_path_factory.mktemp("replay")
    path, result = str(top / "run.bag"), str(top / "result.json")
    with open(str(top / "record.log"), "w") as log:
        assert launch_docking(*START, result, str(top / "log"),
                              ["record:=true", "bag:=" + path, "time_limit:=%g" % TIME_LIMIT],
                              300, log)
    assert os.path.exists(path), open(str(top / "record.log")).read()[-3000:]
    return path


@pytest.fixture(scope="module")
def replay(bag, tmp_path_factory):
    """(screenshot (H, W, 3) uint8 RGB, roslaunch's output) of replay.launch on ``bag``."""
    top = tmp_path_factory.mktemp("rviz")
    r, w = os.pipe()
    with open(str(top / "xvfb.log"), "w") as log:
        xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0",
                                 "%dx%dx24" % SCREEN, "-nolisten", "tcp"], pass_fds=(w,),
                                stdout=subprocess.DEVNULL, stderr=log)
    os.close(w)
    with os.fdopen(r) as f:  # the display's number and a newline, once it accepts clients
        disp = ":" + f.readline().strip()
    assert disp != ":", open(str(top / "xvfb.log")).read()
    port = MasterPort()  # held until the launch has ended
    uri = port.uri
    env = dict(os.environ, DISPLAY=disp, ROS_MASTER_URI=uri, ROS_LOG_DIR=str(top / "log"),
               ROS_HOME=str(top / "ros"))
    out = str(top / "replay.log")
    with open(out, "w") as log:
        launch = subprocess.Popen(["roslaunch", "-p", str(port.port), "autocharge", "replay.launch",
                                   "bag:=" + bag, "pause:=true"], env=env, stdout=log,
                                  stderr=subprocess.STDOUT, start_new_session=True)
    try:
        # play only once rviz listens to everything it draws, or it would miss the start
        master = rosgraph.Master("/test_rviz_replay", master_uri=uri)

        def rviz_listens():
            assert launch.poll() is None, "the launch ended: " + open(out).read()[-3000:]
            try:
                subs = dict(master.getSystemState()[1])
            except Exception:  # the master is not up yet
                return False
            return all(node in subs.get(topic, ()) for topic, node in LISTENERS)
        wait_for("rviz to subscribe", rviz_listens)

        def player_ready():  # on a busy machine rviz can be up before the player's service
            try:
                master.lookupService("/play/pause_playback")
                return True
            except Exception:  # not registered yet
                return False
        wait_for("the player's pause_playback service", player_ready)
        time.sleep(1.0)  # connections follow the registrations
        subprocess.run(["rosservice", "call", "/play/pause_playback", "data: false"], env=env,
                       check=True, stdout=subprocess.DEVNULL, timeout=30)
        # the player is the only node that ends by itself ("process has finished cleanly")
        wait_for("the bag to end", lambda: "has finished cleanly" in open(out).read()
                 or launch.poll() is not None)
        shot = settled_screenshot(disp)  # rviz has drawn the last state
        assert launch.poll() is None, \
            "the launch ended (rviz must stay open after the bag): " + open(out).read()[-3000:]
    finally:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(30)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.wait()
        port.release()
        xvfb.terminate()
        xvfb.wait()
    cv2.imwrite(str(top / "screenshot.png"), cv2.cvtColor(shot, cv2.COLOR_RGB2BGR))
    return shot, open(out).read()


def settled_screenshot(disp, timeout=WAIT):
    """The screen once rviz's 3D view has stopped changing: SETTLED pairs of screenshots in a
    row, SETTLE apart, whose 3D views are equal (at most ``timeout`` [s] of wall clock)."""
    shot, equal = screenshot(disp), 0
    end = time.monotonic() + timeout
    while equal < SETTLED and time.monotonic() < end:
        time.sleep(SETTLE)
        again = screenshot(disp)
        v = View(again)
        area = (slice(v.top, v.bottom + 1), slice(v.left, v.right + 1))
        equal = equal + 1 if np.array_equal(shot[area], again[area]) else 0
        shot = again
    return shot


def screenshot(disp):
    """The whole X screen as (H, W, 3) uint8 RGB."""
    d = display.Display(disp)
    try:
        root = d.screen().root
        g = root.get_geometry()
        raw = root.get_image(0, 0, g.width, g.height, X.ZPixmap, 0xffffffff)
        return np.frombuffer(raw.data, np.uint8).reshape(g.height, g.width, 4)[:, :, 2::-1].copy()
    finally:
        d.close()


def last(bag_path, topic):
    msg = None
    with rosbag.Bag(bag_path) as b:
        for _, msg, _ in b.read_messages([topic]):
            pass
    assert msg is not None, topic
    return msg


def yaw_of(q):
    return np.arctan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class View:
    """World (x, y) [m] -> screen pixel (column, row) of docking.rviz's top-down 3D view."""

    def __init__(self, shot):
        with open(RVIZ_CONFIG) as f:
            view = yaml.safe_load(f)["Visualization Manager"]["Views"]["Current"]
        self.scale, self.x, self.y = view["Scale"], view["X"], view["Y"]  # [px/m], [m], [m]
        # the 3D panel: the rows and columns mostly of the background colour
        bg = np.all(shot == BACKGROUND, axis=2)
        cols = np.nonzero(bg.mean(axis=0) > 0.5)[0]
        rows = np.nonzero(bg[:, cols].mean(axis=1) > 0.5)[0]
        self.left, self.right, self.top, self.bottom = cols[0], cols[-1], rows[0], rows[-1]

    def pixel(self, x, y):
        cx, cy = (self.left + self.right + 1) / 2.0, (self.top + self.bottom + 1) / 2.0
        return cx + (x - self.x) * self.scale, cy - (y - self.y) * self.scale


def colour_mask(shot, colour):
    """Pixels of ``colour``, or of it blended with the background by at least BLEND_MIN (rviz
    draws lines anti-aliased: a one-pixel line is often two pixels of half the colour)."""
    d = shot.astype(float) - BACKGROUND
    c = np.subtract(colour, BACKGROUND, dtype=float)
    share = d @ c / (c @ c)
    residual = np.abs(d - share[:, :, None] * c).max(axis=2)
    return (share >= BLEND_MIN) & (share <= 1.0 + COLOUR_TOL / 255.0) & (residual <= COLOUR_TOL)


def chassis_share(shot, view, x, y, yaw):
    """Share [-] of CHASSIS_BOX at base_link pose (x, y, yaw) drawn chassis blue."""
    blue = colour_mask(shot, CHASSIS)
    x0, x1, y0, y1 = CHASSIS_BOX
    hits = total = 0
    for bx in np.arange(x0, x1, 0.5 / view.scale):
        for by in np.arange(y0, y1, 0.5 / view.scale):
            u, v = view.pixel(x + bx * np.cos(yaw) - by * np.sin(yaw),
                              y + bx * np.sin(yaw) + by * np.cos(yaw))
            hits += blue[int(round(v)), int(round(u))]
            total += 1
    return hits / float(total)


def test_rviz_stays_open_and_prints_no_tf_warning(replay):
    _, log = replay
    warnings = [line for line in log.splitlines() if TF_WARNINGS.search(line)]
    assert not warnings, "\n".join(warnings[:10])
    assert "[ERROR]" not in log, log[-3000:]


def test_recording_prints_no_kdl_root_inertia_warning(bag):
    with open(os.path.join(os.path.dirname(bag), "record.log")) as f:
        log = f.read()
    assert "robot_state_publisher" in log  # the recording's output is there
    assert KDL_WARNING not in log


def test_robot_is_drawn_where_the_bag_ends(replay, bag):
    shot, _ = replay
    view = View(shot)
    p = last(bag, "ground_truth/odom").pose.pose
    end = (p.position.x, p.position.y, yaw_of(p.orientation))
    assert np.hypot(end[0] - START[0], end[1] - START[1]) > 0.2  # it moved: a test that can fail
    assert chassis_share(shot, view, *end) >= CHASSIS_SHARE
    assert chassis_share(shot, view, *START) <= ELSEWHERE_SHARE


def test_path_is_drawn_along_the_bag_path(replay, bag):
    shot, _ = replay
    view = View(shot)
    path = last(bag, "robot_path")
    assert path.header.frame_id == "world"
    p = last(bag, "ground_truth/odom").pose.pose.position
    # the bag's path, densely sampled, as pixels
    xy = np.array([(q.pose.position.x, q.pose.position.y) for q in path.poses])
    dense = np.concatenate([np.linspace(a, b, 20, endpoint=False) for a, b in zip(xy, xy[1:])])
    dense = dense[np.hypot(dense[:, 0] - p.x, dense[:, 1] - p.y) > ROBOT_CLEAR]
    assert len(dense) > 50
    expected = np.array([view.pixel(x, y) for x, y in dense])
    orange = colour_mask(shot, PATH)
    orange[:, :view.left] = False  # the 3D view only
    rows, cols = np.nonzero(orange)
    drawn = np.stack([cols, rows], axis=1).astype(float)
    assert len(drawn) > 20
    dist = np.hypot(*(expected[:, None, :] - drawn[None, :, :]).transpose(2, 0, 1))
    assert np.mean(dist.min(axis=1) <= PATH_NEAR) >= PATH_SHARE  # every part of it is drawn
    assert np.mean(dist.min(axis=0) <= PATH_NEAR) >= PATH_SHARE  # and drawn nowhere else


def test_camera_panel_shows_the_last_frame(replay, bag):
    shot, _ = replay
    view = View(shot)
    msg = last(bag, "camera/image_raw/compressed")
    assert msg.format == "rgb8; jpeg compressed bgr8"
    frame, _ = decompress(msg.format, msg.data)
    panel = cv2.cvtColor(shot[:, :view.left], cv2.COLOR_RGB2GRAY)
    gray = cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY)
    best = 0.0
    for scale in np.arange(0.15, 0.6, 0.005):  # the panel's size is rviz's layout
        t = cv2.resize(gray, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        if t.shape[0] < panel.shape[0] and t.shape[1] < panel.shape[1]:
            best = max(best, cv2.minMaxLoc(cv2.matchTemplate(panel, t, cv2.TM_CCOEFF_NORMED))[1])
    assert best >= IMAGE_MATCH
