"""Figures of a recorded docking run, read from a ROS 1 bag without ROS (rosbags + matplotlib).

Reads, by topic-name suffix (so namespaced recordings work):

=================  ============================  =============================================
suffix             type                          used for
=================  ============================  =============================================
ground_truth/odom  nav_msgs/Odometry (world)     path from above, detector check
odom               nav_msgs/Odometry             path from above (aligned to the truth)
cmd_vel            geometry_msgs/Twist           speeds against distance
distance_angle     autocharge/DistanceAngle      speeds against distance, values against time
docking_state      autocharge/DockingState       phase switches (and values if no distance_angle)
ar_pose_marker     autocharge/AlvarMarkers       detector against ground truth
=================  ============================  =============================================

and writes ``path.png`` (thesis figure 6.1), ``speeds.png`` (thesis figure 4.11),
``distance_angle.png`` and ``detector.png``; a figure whose topics are missing is skipped with
a one-line note. Message types are built from the definitions stored in the bag, so the
package's own messages need no ROS install.

Times: ``t`` is the recorder's receive time [s] (one clock for every topic, also for Twist,
which has no header); ``stamp`` the header stamp [s] (NaN without one), used where the latency
between topics matters (detector against ground truth).
"""
import argparse
import math
import os
import sys
from typing import Dict, List  # noqa: F401 (type comments)

import numpy as np
from matplotlib.figure import Figure
from rosbags.rosbag1 import Reader, ReaderError
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore

from autocharge import geometry
from autocharge.docking.database import load_docks, package_docks, station_outline
from autocharge.robot_model import package_file, package_robot, package_station

# The stations are where the dock database (config/docks.yaml, ``--docks``) puts them, their
# shape and tag mount urdf/station.urdf's; the camera mount is urdf/robot.urdf's.

MAX_AGE = 0.5      # [s] default: oldest distance_angle a cmd_vel is paired with
MAX_GAP = 0.5      # [s] ground truth is not interpolated across gaps longer than this
ARROW_LEN = 0.15   # [m] start/end pose arrows

PHASE_COLOURS = {"waiting": "tab:gray", "phase1": "tab:orange", "phase2": "tab:blue",
                 "docked": "tab:green", "tag_lost": "tab:red"}

# name -> (topic suffix, accepted message types)
TOPICS = {
    "truth": ("ground_truth/odom", ("nav_msgs/msg/Odometry",)),
    "odom": ("odom", ("nav_msgs/msg/Odometry",)),
    "cmd_vel": ("cmd_vel", ("geometry_msgs/msg/Twist",)),
    "distance_angle": ("distance_angle", ("autocharge/msg/DistanceAngle",)),
    "docking_state": ("docking_state", ("autocharge/msg/DockingState",)),
    "markers": ("ar_pose_marker", ("autocharge/msg/AlvarMarkers",
                                   "ar_track_alvar_msgs/msg/AlvarMarkers")),
}


class BagError(Exception):
    """The bag cannot be opened or read."""


class Series:
    """One topic's messages as equally long numpy columns, ordered by receive time ``t``."""

    def __init__(self, topic, columns):
        self.topic = topic
        self.columns = columns  # name -> np.ndarray

    def __getitem__(self, name):
        return self.columns[name]

    def __len__(self):
        return len(self.columns["t"])


class BagData:
    """Everything read from one bag: ``series`` by name (keys of TOPICS) and ``notes``."""

    def __init__(self, series, notes):
        self.series: Dict[str, Series] = series
        self.notes: List[str] = notes

    def get(self, name):
        s = self.series.get(name)
        return s if s is not None and len(s) > 0 else None

    def start_time(self):
        """Earliest receive time [s] of the series read (0 if none)."""
        firsts = [s["t"][0] for s in self.series.values() if len(s)]
        return float(min(firsts)) if firsts else 0.0


# --- topic selection -----------------------------------------------------------------------

def topic_matches(topic, suffix):
    """True if ``topic`` is ``suffix`` in any namespace (``/robot/odom`` matches ``odom``,
    ``/my_odom`` does not)."""
    name = "/" + topic.strip("/")
    return name == "/" + suffix or name.endswith("/" + suffix)


def select_topics(topic_types):
    """Pick one topic per TOPICS entry from ``{topic: msgtype}``.

    A topic belongs to the longest suffix it matches (``/ground_truth/odom`` is the truth, not
    ``odom``); among several candidates the least namespaced wins. Returns
    ``({name: topic}, notes)``.
    """
    candidates = {name: [] for name in TOPICS}
    for topic, msgtype in topic_types.items():
        fits = [(len(suffix), name) for name, (suffix, types) in TOPICS.items()
                if topic_matches(topic, suffix) and msgtype in types]
        if fits:
            candidates[max(fits)[1]].append(topic)
    chosen, notes = {}, []
    for name, topics in candidates.items():
        if not topics:
            continue
        topics.sort(key=lambda x: (x.count("/"), x))
        chosen[name] = topics[0]
        if len(topics) > 1:
            notes.append("%s: using %s, ignoring %s" % (name, topics[0], ", ".join(topics[1:])))
    return chosen, notes


# --- reading ---------------------------------------------------------------------------------

def _stamp(header):
    """Header stamp [s], NaN when unset (zero)."""
    s = header.stamp.sec + 1e-9 * header.stamp.nanosec
    return s if s > 0 else math.nan


def _odometry_rows(msg):
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    try:
        yaw = geometry.yaw_from_quaternion((q.x, q.y, q.z, q.w))
    except ValueError:  # zero or non-finite quaternion: the row is dropped
        yaw = math.nan
    return [dict(stamp=_stamp(msg.header), x=p.x, y=p.y, yaw=yaw)]


def _twist_rows(msg):
    return [dict(stamp=math.nan, linear=msg.linear.x, angular=msg.angular.z)]


def _distance_angle_rows(msg):
    return [dict(stamp=_stamp(msg.header), distance=msg.distance, angle=msg.angle,
                 orientation=msg.orientation)]


def _docking_state_rows(msg):
    return [dict(stamp=_stamp(msg.header), phase=msg.phase, distance=msg.distance,
                 angle=msg.angle, orientation=msg.orientation, linear=msg.linear,
                 angular=msg.angular)]


def _marker_rows(msg):
    rows = []
    for m in msg.markers:
        p, q = m.pose.pose.position, m.pose.pose.orientation
        stamps = [_stamp(m.pose.header), _stamp(m.header), _stamp(msg.header)]
        stamp = next((s for s in stamps if not math.isnan(s)), math.nan)
        norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
        if not norm > 1e-9:  # no rotation (also NaN): the row is dropped
            norm = math.nan
        rows.append(dict(stamp=stamp, id=m.id, x=p.x, y=p.y, z=p.z,
                         qx=q.x / norm, qy=q.y / norm, qz=q.z / norm, qw=q.w / norm))
    return rows


# name -> (row extractor, columns that must be finite for a row to be kept)
_EXTRACT = {
    "truth": (_odometry_rows, ("x", "y", "yaw")),
    "odom": (_odometry_rows, ("x", "y", "yaw")),
    "cmd_vel": (_twist_rows, ("linear", "angular")),
    "distance_angle": (_distance_angle_rows, ("distance", "angle", "orientation")),
    "docking_state": (_docking_state_rows, ()),  # NaN values are legitimate (tag_lost)
    "markers": (_marker_rows, ("x", "y", "z", "qx", "qy", "qz", "qw")),
}


def _typestores(connections, notes):
    """Connection id -> typestore holding its type, built from the bag's own definitions
    (rosbags get_types_from_msg); ROS 1 Noetic's standard types for a connection without one."""
    bag_store = get_typestore(Stores.EMPTY)
    noetic = None
    stores = {}
    for c in connections:
        if c.msgdef.data:
            try:
                bag_store.register(get_types_from_msg(c.msgdef.data, c.msgtype))
            except TypesysError as e:
                notes.append("%s: message definition not usable (%s), topic skipped" % (c.topic, e))
                continue
            stores[c.id] = bag_store
        else:
            noetic = noetic or get_typestore(Stores.ROS1_NOETIC)
            if c.msgtype in noetic.fielddefs:
                stores[c.id] = noetic
            else:
                notes.append("%s: no message definition for %s in the bag, topic skipped"
                             % (c.topic, c.msgtype))
    return stores


def read_bag(path):
    """Read the TOPICS series out of ROS 1 bag ``path`` into a BagData.

    Rows with non-finite values (or no valid rotation) and messages that cannot be decoded are
    dropped and counted in a note. Raises BagError when the file is not a readable bag.
    """
    rows, topic_of, dropped = {}, {}, {}
    try:
        with Reader(path) as reader:
            chosen, notes = select_topics({c.topic: c.msgtype for c in reader.connections})
            name_of = {topic: name for name, topic in chosen.items()}
            conns = [c for c in reader.connections if c.topic in name_of]
            stores = _typestores(conns, notes)
            conns = [c for c in conns if c.id in stores]
            # messages(connections=[]) would mean every connection
            for conn, t_ns, raw in (reader.messages(connections=conns) if conns else ()):
                name = name_of[conn.topic]
                topic_of[name] = conn.topic
                extract, finite = _EXTRACT[name]
                try:
                    out = extract(stores[conn.id].deserialize_ros1(raw, conn.msgtype))
                except Exception:  # noqa: BLE001 - any decoding failure: drop and count
                    out = [None]
                for row in out:
                    if row is not None and all(math.isfinite(row[k]) for k in finite):
                        row["t"] = t_ns * 1e-9
                        rows.setdefault(name, []).append(row)
                    else:
                        dropped[name] = dropped.get(name, 0) + 1
    except (ReaderError, OSError) as e:
        raise BagError("cannot read bag %s: %s" % (path, e))
    for name, n in sorted(dropped.items()):
        notes.append("%s: %d sample(s) dropped (not decodable, non-finite or no rotation)"
                     % (chosen[name], n))
    series = {}
    for name, rs in rows.items():
        rs.sort(key=lambda r: r["t"])
        cols = {}
        for key in rs[0]:
            cols[key] = np.array([r[key] for r in rs], dtype=object if key == "phase" else float)
        series[name] = Series(topic_of[name], cols)
    return BagData(series, notes)


# --- time matching and phases ---------------------------------------------------------------

def match_by_time(t_query, t_ref, max_age):
    """Index of the latest ``t_ref`` at or before each ``t_query`` [s], -1 where there is none
    or it is older than ``max_age`` [s]. ``t_ref`` must be sorted."""
    t_query = np.asarray(t_query, dtype=float)
    t_ref = np.asarray(t_ref, dtype=float)
    idx = np.searchsorted(t_ref, t_query, side="right") - 1
    ok = idx >= 0
    ok[ok] = t_query[ok] - t_ref[idx[ok]] <= max_age
    return np.where(ok, idx, -1)


def interpolate(t_query, t_ref, values, max_gap=MAX_GAP):
    """``values`` (sampled at sorted ``t_ref`` [s]) linearly interpolated at ``t_query``; NaN
    outside ``t_ref``'s range and where the two neighbours are more than ``max_gap`` [s] apart.
    Angles: pass np.unwrap()ped values and wrap the result."""
    t_query = np.asarray(t_query, dtype=float)
    t_ref = np.asarray(t_ref, dtype=float)
    out = np.interp(t_query, t_ref, np.asarray(values, dtype=float))
    hi = np.clip(np.searchsorted(t_ref, t_query, side="left"), 0, len(t_ref) - 1)
    lo = np.clip(hi - 1, 0, len(t_ref) - 1)
    exact = t_ref[hi] == t_query
    bad = (t_query < t_ref[0]) | (t_query > t_ref[-1]) | (~exact & (t_ref[hi] - t_ref[lo] > max_gap))
    out[bad] = np.nan
    return out


def phase_switches(t, phases):
    """``[(t [s], phase), ...]``: the first phase and every change of it."""
    out = []
    for ti, ph in zip(t, phases):
        if not out or ph != out[-1][1]:
            out.append((float(ti), str(ph)))
    return out


# --- geometry of the checks ------------------------------------------------------------------

def default_camera_offset():
    """(x, y) [m] of camera_link in base_link: the robot URDF's."""
    camera = package_robot().camera
    return camera[0], camera[1]


def tag_in_world(dock, station=None):
    """4x4 T_world_tag of a dock's tag (ar_track_alvar's tag frame: z out of the face, x to
    the right seen from the front, y up): the station's pose from the dock database, the tag's
    mount on it from the station URDF (``station``: a StationModel, default the package's)."""
    return dock.T_world_station() @ (station or package_station()).T_station_tag()


def camera_xy_from_marker(position, quaternion, t_world_tag):
    """Camera position (x, y) [m] in world from one tag pose in the camera frame (position [m],
    quaternion (x, y, z, w)) and the tag's pose in the world (4x4). Only the camera position
    is used, so the camera frame's axis convention (body or optical) does not matter."""
    p = t_world_tag @ geometry.invert(geometry.transform(position, quaternion))[:, 3]
    return float(p[0]), float(p[1])


def offset_points(x, y, yaw, dx, dy):
    """Points at (dx, dy) [m] in the body frame of poses (x, y [m], yaw [rad])."""
    c, s = np.cos(yaw), np.sin(yaw)
    return x + c * dx - s * dy, y + s * dx + c * dy


def align_planar(x, y, yaw, first_truth):
    """Poses of a drifting frame (odom) moved so that the first one lands on ``first_truth``
    (x, y [m], yaw [rad]) in world."""
    xt, yt, yawt = first_truth
    d = geometry.angle_diff(yawt, yaw[0])
    c, s = math.cos(d), math.sin(d)
    dx, dy = x - x[0], y - y[0]
    return (xt + c * dx - s * dy, yt + s * dx + c * dy,
            np.array([geometry.wrap_angle(a + d) for a in yaw]))


def _clock(a, b):
    """Column to match ``a`` and ``b`` on: header stamps if both have them, else receive time."""
    key = "stamp"
    if not (np.all(np.isfinite(a[key])) and np.all(np.isfinite(b[key]))):
        key = "t"
    return key


# --- figures ---------------------------------------------------------------------------------

def _draw_stations(ax, docks):
    """Every dock's station body, wall and tag perpendicular line (labelled once)."""
    station = package_station()
    for i, dock in enumerate(docks.values()):
        ax.fill(*station_outline(dock, station.body), color="0.6",
                label="station" if i == 0 else None)
        ax.fill(*station_outline(dock, station.wall), color="k", label="wall" if i == 0 else None)
        far = 3.0  # [m] of the tag's perpendicular line drawn
        ax.plot([dock.x, dock.x + far * math.cos(dock.yaw)],
                [dock.y, dock.y + far * math.sin(dock.yaw)], color="tab:purple", ls="--", lw=1,
                label="tag perpendicular" if i == 0 else None)


def _arrow(ax, x, y, yaw, colour, label):
    ax.annotate("", xy=(x + ARROW_LEN * math.cos(yaw), y + ARROW_LEN * math.sin(yaw)),
                xytext=(x, y), arrowprops=dict(arrowstyle="-|>", color=colour, lw=2))
    ax.plot([x], [y], "o", color=colour, label=label)


def plot_path(data, path, docks=None):
    """Path from above (thesis figure 6.1). Returns a note if skipped, else None."""
    truth, odom = data.get("truth"), data.get("odom")
    if truth is None and odom is None:
        return "path.png skipped: no ground_truth/odom or odom topic"
    fig = Figure(figsize=(8, 6))
    ax = fig.add_subplot(1, 1, 1)
    ref = truth
    if truth is not None:
        _draw_stations(ax, docks or package_docks())
        ax.plot(truth["x"], truth["y"], color="tab:blue", label="ground truth (%s)" % truth.topic)
    if odom is not None:
        x, y, yaw = odom["x"], odom["y"], odom["yaw"]
        label = "odometry (%s, odom frame)" % odom.topic
        if truth is not None:
            first = [float(interpolate([odom["t"][0]], truth["t"], v)[0])
                     for v in (truth["x"], truth["y"], np.unwrap(truth["yaw"]))]
            if all(math.isfinite(v) for v in first):
                x, y, yaw = align_planar(x, y, yaw, first)
                label = "odometry (%s, aligned to the truth at its start)" % odom.topic
        ax.plot(x, y, color="tab:orange", ls="-.", label=label)
        if ref is None:
            ref = Series(odom.topic, dict(x=x, y=y, yaw=yaw, t=odom["t"]))
    _arrow(ax, ref["x"][0], ref["y"][0], ref["yaw"][0], "tab:green", "start")
    _arrow(ax, ref["x"][-1], ref["y"][-1], ref["yaw"][-1], "tab:red", "end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Path from above (world frame)" if truth is not None
                 else "Path from above (odom frame: no ground truth, station not drawn)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return None


def speeds_against_distance(data, max_age=MAX_AGE):
    """(distance [m], linear [m/s], angular [rad/s], phase or None) of every cmd_vel paired
    with the latest distance_angle at most ``max_age`` [s] older (receive times), or None."""
    cmd, da = data.get("cmd_vel"), data.get("distance_angle")
    if cmd is None or da is None:
        return None
    idx = match_by_time(cmd["t"], da["t"], max_age)
    ok = idx >= 0
    phases = None
    ds = data.get("docking_state")
    if ds is not None:
        pidx = match_by_time(cmd["t"][ok], ds["t"], max_age)
        phases = np.array([ds["phase"][i] if i >= 0 else "" for i in pidx], dtype=object)
    return da["distance"][idx[ok]], cmd["linear"][ok], cmd["angular"][ok], phases


def plot_speeds(data, path, max_age=MAX_AGE):
    """Linear and angular speed against distance (thesis figure 4.11)."""
    pairs = speeds_against_distance(data, max_age)
    if pairs is None:
        return "speeds.png skipped: needs cmd_vel and distance_angle"
    d, v, w, phases = pairs
    if len(d) == 0:
        return "speeds.png skipped: no cmd_vel within %.2g s after a distance_angle" % max_age
    fig = Figure(figsize=(8, 6))
    axes = [fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)]
    for ax, values, label in zip(axes, (v, w), ("linear [m/s]", "angular [rad/s]")):
        if phases is None:
            ax.plot(d, values, ".", ms=4)
        else:
            for ph in sorted(set(phases)):
                sel = phases == ph
                ax.plot(d[sel], values[sel], ".", ms=4, label=ph or "(no state)",
                        color=PHASE_COLOURS.get(ph, "k"))
            ax.legend(loc="best", fontsize="small")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_title("cmd_vel against distance to the tag")
    axes[1].set_xlabel("distance [m]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return None


def plot_distance_angle(data, path):
    """Distance, angle and orientation against time, with the phase switches marked."""
    src = data.get("distance_angle")
    if src is None:
        src = data.get("docking_state")
    if src is None:
        return "distance_angle.png skipped: no distance_angle or docking_state topic"
    t0 = data.start_time()
    fig = Figure(figsize=(8, 7))
    axes = [fig.add_subplot(3, 1, i + 1) for i in range(3)]
    t = src["t"] - t0
    axes[0].plot(t, src["distance"], ".-", ms=3)
    axes[1].plot(t, np.degrees(src["angle"]), ".-", ms=3)
    axes[2].plot(t, np.degrees(src["orientation"]), ".-", ms=3)
    for ax, label in zip(axes, ("distance [m]", "angle [deg]", "orientation [deg]")):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    ds = data.get("docking_state")
    if ds is not None:
        for ts, ph in phase_switches(ds["t"], ds["phase"]):
            for ax in axes:
                ax.axvline(ts - t0, color=PHASE_COLOURS.get(ph, "k"), ls="--", lw=1)
            axes[0].annotate(ph, (ts - t0, 1.0), xycoords=("data", "axes fraction"),
                             rotation=90, va="top", ha="right", fontsize="small",
                             color=PHASE_COLOURS.get(ph, "k"))
    axes[0].set_title("%s against time%s" % (src.topic, "" if ds is not None
                                              else " (no docking_state: phases not marked)"))
    axes[2].set_xlabel("time since the start of the bag [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return None


def detector_against_truth(data, camera_offset=None, docks=None):
    """Camera positions from the detector and from the ground truth at the detector's times.

    Uses the most frequent tag id and the dock that carries it (``docks``: id -> Dock, default
    the package's database); ``camera_offset`` (x, y) [m] of the camera in base_link, default
    the robot URDF's. Returns ``(t [s], detected (N, 2) [m], truth (N, 2) [m])`` (truth NaN
    where it cannot be interpolated), or None without markers, truth or such a dock.
    """
    camera_offset = camera_offset or default_camera_offset()
    markers, truth = data.get("markers"), data.get("truth")
    if markers is None or truth is None:
        return None
    ids, counts = np.unique(markers["id"], return_counts=True)
    tag_id = int(ids[np.argmax(counts)])
    dock = next((d for d in (docks or package_docks()).values() if d.tag_id == tag_id), None)
    if dock is None:
        return None
    t_world_tag = tag_in_world(dock)
    sel = markers["id"] == tag_id
    det = np.array([camera_xy_from_marker((x, y, z), (qx, qy, qz, qw), t_world_tag)
                    for x, y, z, qx, qy, qz, qw
                    in zip(*(markers[k][sel] for k in ("x", "y", "z", "qx", "qy", "qz", "qw")))])
    clock = _clock(markers, truth)
    tq = markers[clock][sel]
    tx = interpolate(tq, truth[clock], truth["x"])
    ty = interpolate(tq, truth[clock], truth["y"])
    tyaw = interpolate(tq, truth[clock], np.unwrap(truth["yaw"]))
    cx, cy = offset_points(tx, ty, tyaw, camera_offset[0], camera_offset[1])
    return markers["t"][sel], det, np.column_stack([cx, cy])


def plot_detector(data, path, camera_offset=None, docks=None):
    """Detector's camera position against the ground truth: from above and the error in time."""
    camera_offset = camera_offset or default_camera_offset()
    docks = docks or package_docks()
    res = detector_against_truth(data, camera_offset, docks)
    if res is None:
        return ("detector.png skipped: needs ar_pose_marker and ground_truth/odom, and a dock "
                "carrying the marker's tag")
    t, det, tru = res
    err = np.hypot(det[:, 0] - tru[:, 0], det[:, 1] - tru[:, 1])
    fig = Figure(figsize=(11, 5))
    ax = fig.add_subplot(1, 2, 1)
    _draw_stations(ax, docks)
    truth = data.get("truth")
    x, y = offset_points(truth["x"], truth["y"], truth["yaw"], camera_offset[0], camera_offset[1])
    ax.plot(x, y, color="tab:blue", label="camera, ground truth")
    ax.plot(det[:, 0], det[:, 1], ".", ms=3, color="tab:red", label="camera, from the tag pose")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax2 = fig.add_subplot(1, 2, 2)
    ok = np.isfinite(err)
    ax2.plot(t[ok] - data.start_time(), err[ok], ".", ms=3)
    ax2.set_xlabel("time since the start of the bag [s]")
    ax2.set_ylabel("position error [m]")
    ax2.grid(True, alpha=0.3)
    ax2.set_title("median %.3f m, max %.3f m (%d detections)"
                  % (np.median(err[ok]), np.max(err[ok]), int(ok.sum())) if ok.any()
                  else "no detection inside the ground truth's time range")
    fig.suptitle("Detector (%s) against ground truth, camera offset (%.3f, %.3f) m"
                 % (data.get("markers").topic, camera_offset[0], camera_offset[1]))
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return None


def plot_all(data, out_dir, max_age=MAX_AGE, camera_offset=None, docks=None):
    """Write every figure the bag has the topics for. Returns ``(written paths, notes)``.
    ``camera_offset`` and ``docks`` as detector_against_truth."""
    docks = docks or package_docks()
    os.makedirs(out_dir, exist_ok=True)
    written, notes = [], list(data.notes)
    jobs = [("path.png", lambda p: plot_path(data, p, docks)),
            ("speeds.png", lambda p: plot_speeds(data, p, max_age)),
            ("distance_angle.png", lambda p: plot_distance_angle(data, p)),
            ("detector.png", lambda p: plot_detector(data, p, camera_offset, docks))]
    for name, job in jobs:
        path = os.path.join(out_dir, name)
        note = job(path)
        if note is None:
            written.append(path)
        else:
            notes.append(note)
    return written, notes


def main(argv=None):
    """``plot_bag BAG [--out DIR]``: exit code 0 if a figure was written, 1 if none, 2 if the
    bag cannot be read."""
    parser = argparse.ArgumentParser(prog="plot_bag", description=__doc__.split("\n")[0])
    parser.add_argument("bag", help="ROS 1 bag of a docking run")
    parser.add_argument("--out", help="output directory (default: <bag name>_plots next to it)")
    parser.add_argument("--max-age", type=float, default=MAX_AGE,
                        help="[s] oldest distance_angle paired with a cmd_vel (default %(default)s)")
    parser.add_argument("--camera-offset", type=float, nargs=2, metavar=("DX", "DY"),
                        help="[m] camera position in base_link, for the detector check "
                             "(default: urdf/robot.urdf's camera_link)")
    parser.add_argument("--docks", default=package_file("config", "docks.yaml"),
                        help="dock database of the run: where the stations and tags are "
                             "(default config/docks.yaml)")
    args = parser.parse_args(argv)
    out = args.out or os.path.splitext(args.bag)[0] + "_plots"
    try:
        data = read_bag(args.bag)
    except BagError as e:
        sys.stderr.write("plot_bag: %s\n" % e)
        return 2
    try:
        docks = load_docks(args.docks)
    except ValueError as e:
        sys.stderr.write("plot_bag: %s\n" % e)
        return 2
    written, notes = plot_all(data, out, args.max_age,
                              tuple(args.camera_offset) if args.camera_offset else None, docks)
    for note in notes:
        sys.stdout.write("plot_bag: %s\n" % note)
    for path in written:
        sys.stdout.write("plot_bag: wrote %s\n" % path)
    return 0 if written else 1
