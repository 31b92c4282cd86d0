"""Reading a recorded docking run out of a ROS 1 bag without ROS (rosbags): the series
autocharge.analysis.bagplot draws, and the time matching between them.

Reads, by topic-name suffix (so namespaced recordings work), the topics of ``TOPICS`` (the
table in autocharge.analysis.bagplot). Message types are built from the definitions stored in
the bag, so the package's own messages need no ROS install.

Times: ``t`` is the recorder's receive time [s] (one clock for every topic, also for Twist,
which has no header); ``stamp`` the header stamp [s] (NaN without one), used where the latency
between topics matters (detector against ground truth).
"""
import math
from typing import Dict, List

import numpy as np
from rosbags.rosbag1 import Reader, ReaderError
from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore

from autocharge import geometry

MAX_GAP = 0.5      # [s] ground truth is not interpolated across gaps longer than this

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
