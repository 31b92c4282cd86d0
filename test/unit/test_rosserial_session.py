"""rosserial host session against byte strings (a scripted device) and a fake ROS side; then
the serial link and the session over a real pty pair. Expected frames are spelled out by hand."""
import os
import select
import struct
import time

import pytest

from autocharge.rosserial import codec, messages
from autocharge.rosserial.link import SerialBridgeConfig, LinkError, SerialLink
from autocharge.rosserial.messages import (LOG_DEBUG, LOG_ERROR, LOG_FATAL, LOG_INFO, LOG_WARN,
                                           TopicInfo)
from autocharge.rosserial.session import (LOST_SYNC_MESSAGE, NO_SYNC_MESSAGE, SendError, Session,
                                          TopicError)
from autocharge.config import ConfigError

SYNC_TIMEOUT = 15.0   # [s] the real host's
PTY_WAIT = 2.0        # [s] longest wait for bytes over the pty
VECTOR3_MD5 = "4a842b65f413084dc2b10fb484ea7f17"
ROS_TIME = (1700000000, 5)  # (sec, nsec) the fake ROS side reports

REQUEST_TOPICS = bytes.fromhex("ff fe 00 00 ff 00 00 ff")
TX_STOP = bytes.fromhex("ff fe 00 00 ff 0b 00 f4")
TIME_REQUEST = bytes.fromhex("ff fe 08 00 f7 0a 00") + bytes(8) + bytes.fromhex("f5")
# Answer to it at ROS_TIME: sec 0x6553f100, nsec 5; msgChk = 255 - (10 + 0x00+0xf1+0x53+0x65 + 5)
# % 256 = 255 - 440 % 256 = 71 = 0x47.
TIME_REPLY = bytes.fromhex("ff fe 08 00 f7 0a 00 00 f1 53 65 05 00 00 00 47")

WHEEL_ENCODER = TopicInfo(125, "wheel_encoder", "geometry_msgs/Vector3", VECTOR3_MD5, 280)
MOTOR_PWM = TopicInfo(100, "motor_pwm", "geometry_msgs/Vector3", VECTOR3_MD5, 280)


def device_frame(topic_id, payload):
    return codec.encode_frame(topic_id, payload)


def topic_info_frame(kind, info):
    return device_frame(kind, messages.encode_topic_info(info))


HANDSHAKE = (TIME_REQUEST + topic_info_frame(codec.ID_PUBLISHER, WHEEL_ENCODER)
             + topic_info_frame(codec.ID_SUBSCRIBER, MOTOR_PWM))


class FakeRos:
    """The handler side: records what the session asks of ROS."""

    def __init__(self):
        self.logs = []          # (level, text)
        self.publishers = []    # TopicInfo
        self.subscribers = []   # TopicInfo
        self.published = []     # (TopicInfo, payload)
        self.params = {}
        self.refuse = set()     # topic names whose type "does not match"

    def ros_time(self):
        return ROS_TIME

    def add_publisher(self, info):
        if info.topic_name in self.refuse:
            raise TopicError("Checksum does not match: %s,%s" % (VECTOR3_MD5, info.md5sum))
        self.publishers.append(info)

    def add_subscriber(self, info):
        if info.topic_name in self.refuse:
            raise TopicError("unknown message type %s" % info.message_type)
        self.subscribers.append(info)

    def publish(self, info, payload):
        self.published.append((info, payload))

    def get_param(self, name):
        return self.params.get(name)

    def log(self, level, text):
        self.logs.append((level, text))

    def texts(self, level=None):
        return [t for lv, t in self.logs if level is None or lv == level]


@pytest.fixture
def ros():
    return FakeRos()


@pytest.fixture
def written():
    return []


@pytest.fixture
def session(ros, written):
    s = Session(written.append, ros, sync_timeout=SYNC_TIMEOUT)
    s.start(0.0)
    return s


def test_start_requests_topics(session, ros, written):
    assert written == [REQUEST_TOPICS]
    assert "Requesting topics" in ros.texts(LOG_INFO)


def test_handshake(session, ros, written):
    session.feed(HANDSHAKE, 0.5)
    assert written[1:] == [TIME_REPLY]
    assert ros.publishers == [WHEEL_ENCODER] and ros.subscribers == [MOTOR_PWM]
    assert session.publishers == {125: WHEEL_ENCODER}
    assert session.subscribers == {"motor_pwm": MOTOR_PWM}
    assert ros.texts(LOG_INFO)[1:] == [
        "Note: publish buffer size is 280 bytes",
        "Setup publisher on wheel_encoder [geometry_msgs/Vector3]",
        "Note: subscribe buffer size is 280 bytes",
        "Setup subscriber on motor_pwm [geometry_msgs/Vector3]"]
    assert session.is_synced(0.5) and session.sync_age(2.5) == pytest.approx(2.0)


def test_second_handshake_logs_notes_once(session, ros):
    session.feed(HANDSHAKE, 0.5)
    n = len(ros.logs)
    session.feed(HANDSHAKE, 1.0)
    assert ros.logs[n:] == []


def test_device_message_is_published(session, ros):
    session.feed(HANDSHAKE, 0.5)
    payload = struct.pack("<3d", 12.0, -3.0, 0.0)
    session.feed(device_frame(125, payload), 0.6)
    assert ros.published == [(WHEEL_ENCODER, payload)]


def test_send_to_device_frame_by_hand(session, written):
    session.feed(HANDSHAKE, 0.5)
    payload = struct.pack("<3d", 100.0, -100.0, 0.0)
    session.send("motor_pwm", payload)
    # 24 = 0x18 bytes, lenChk 255 - 24 = 0xe7, topic 100 = 0x64
    chk = 255 - (0x64 + sum(payload)) % 256
    assert written[-1] == bytes.fromhex("ff fe 18 00 e7 64 00") + payload + bytes([chk])


def test_too_long_for_device_buffer_is_dropped_link_survives(ros, written):
    s = Session(written.append, ros)
    s.start(0.0)
    small = MOTOR_PWM._replace(buffer_size=16)
    s.feed(TIME_REQUEST + topic_info_frame(codec.ID_SUBSCRIBER, small), 0.1)
    n = len(written)
    with pytest.raises(SendError, match="larger than buffer"):
        s.send("motor_pwm", bytes(24))
    assert len(written) == n
    s.send("motor_pwm", bytes(16))   # exactly the buffer: sent
    assert written[-1] == codec.encode_frame(100, bytes(16))


def test_send_to_unannounced_topic_is_refused(session, written):
    with pytest.raises(SendError):
        session.send("cmd_vel", bytes(24))
    assert written == [REQUEST_TOPICS]


def test_md5_mismatch_ignores_topic_without_renegotiating(session, ros, written):
    ros.refuse.add("wheel_encoder")
    session.feed(HANDSHAKE, 0.5)
    assert any(t.startswith("Creation of publisher failed: Checksum does not match")
               for t in ros.texts(LOG_ERROR))
    n = len(written)
    session.feed(device_frame(125, bytes(24)), 0.6)
    assert ros.published == [] and len(written) == n


def test_refused_subscriber(session, ros):
    ros.refuse.add("motor_pwm")
    session.feed(HANDSHAKE, 0.5)
    assert any(t.startswith("Creation of subscriber failed") for t in ros.texts(LOG_ERROR))
    with pytest.raises(SendError):
        session.send("motor_pwm", bytes(24))


def test_unknown_topic_id_requests_topics_rate_limited(session, ros, written):
    session.feed(device_frame(130, b"x"), 1.0)
    assert written[-1] == REQUEST_TOPICS
    assert "Tried to publish before configured, topic id 130" in ros.texts(LOG_ERROR)
    session.feed(device_frame(130, b"x"), 2.5)        # within 2 s: no new request
    assert written.count(REQUEST_TOPICS) == 2
    session.feed(device_frame(130, b"x"), 3.1)
    assert written.count(REQUEST_TOPICS) == 3


def test_never_synced_times_out_with_real_host_message(session, ros, written):
    assert not session.update(SYNC_TIMEOUT)
    assert written == [REQUEST_TOPICS]
    assert session.update(SYNC_TIMEOUT + 0.1)
    assert written == [REQUEST_TOPICS, REQUEST_TOPICS]
    assert ros.texts(LOG_ERROR) == [NO_SYNC_MESSAGE]
    assert NO_SYNC_MESSAGE == ("Unable to sync with device; possible link problem or link "
                               "software version mismatch such as hydro rosserial_python with "
                               "groovy Arduino")
    # the next timeout runs from that request
    assert not session.update(2 * SYNC_TIMEOUT)
    assert session.update(2 * SYNC_TIMEOUT + 0.2)


def test_time_requests_keep_sync_then_loss_is_detected(session, ros, written):
    session.feed(HANDSHAKE, 0.5)
    t = 0.5
    while t < 60.0:    # the device asks every 2.5 s
        t += 2.5
        session.feed(TIME_REQUEST, t)
        assert not session.update(t + 1.0)
    assert ros.texts(LOG_ERROR) == []
    assert not session.update(t + SYNC_TIMEOUT)
    assert session.update(t + SYNC_TIMEOUT + 0.1)
    assert ros.texts(LOG_ERROR) == [LOST_SYNC_MESSAGE]
    assert written[-1] == REQUEST_TOPICS
    assert not session.is_synced(t + SYNC_TIMEOUT + 0.1)
    # still silent: now it is "unable to sync"
    assert session.update(t + 2 * SYNC_TIMEOUT + 0.2)
    assert ros.texts(LOG_ERROR)[-1] == NO_SYNC_MESSAGE


@pytest.mark.parametrize("level", [LOG_DEBUG, LOG_INFO, LOG_WARN, LOG_ERROR, LOG_FATAL])
def test_device_log_forwarded_at_its_level(session, ros, level):
    session.feed(device_frame(codec.ID_LOG, messages.encode_log(level, "battery 7.4 V")), 1.0)
    assert ros.logs[-1] == (level, "battery 7.4 V")


def test_device_log_unknown_level(session, ros):
    session.feed(device_frame(codec.ID_LOG, messages.encode_log(9, "odd")), 1.0)
    assert ros.logs[-1] == (LOG_WARN, "device log with unknown level 9: odd")


def param_request(session, name):
    session.feed(device_frame(codec.ID_PARAMETER_REQUEST, messages.encode_param_request(name)), 1.0)


def test_param_ints_frame_by_hand(session, ros, written):
    ros.params["~pwm_limits"] = [100, 255]
    param_request(session, "~pwm_limits")
    payload = bytes.fromhex("02000000 64000000 ff000000 00000000 00000000")
    assert written[-1] == bytes.fromhex("ff fe 14 00 eb 06 00") + payload + bytes(
        [255 - (6 + 2 + 0x64 + 0xff) % 256])


@pytest.mark.parametrize("value, expected", [
    (7, ([7], [], [])),
    (True, ([1], [], [])),
    (0.25, ([], [0.25], [])),
    ([0.5, 1], ([], [0.5, 1.0], [])),          # mixed int/float: floats
    ("left", ([], [], ["left"])),
    (["a", "bc"], ([], [], ["a", "bc"])),
    ([], ([], [], [])),
])
def test_param_values(session, ros, written, value, expected):
    ros.params["p"] = value
    param_request(session, "p")
    frames = codec.FrameParser().feed(written[-1], 0.0)
    assert frames[0].topic_id == codec.ID_PARAMETER_REQUEST
    assert messages.decode_param_response(frames[0].payload) == expected


@pytest.mark.parametrize("value, error", [
    (None, "Parameter p does not exist"),
    ({"a": 1}, "Cannot send param p because it is a dictionary"),
    ([1, "a"], "All parameters in the list p must be of the same type (int, float or string)"),
    (2 ** 40, "Cannot send param p"),
])
def test_param_not_sent(session, ros, written, value, error):
    if value is not None:
        ros.params["p"] = value
    param_request(session, "p")
    assert written == [REQUEST_TOPICS]   # nothing: the device times out, like the real host
    assert ros.texts(LOG_ERROR)[-1].startswith(error)


def test_service_topics_warned_once(session, ros):
    info = TopicInfo(150, "reset", "std_srvs/Empty", "d41d8cd98f00b204e9800998ecf8427e", 280)
    session.feed(topic_info_frame(codec.ID_SERVICE_SERVER, info) * 2, 1.0)
    assert ros.texts(LOG_WARN) == ["Services are not supported: ignoring reset [std_srvs/Empty]"]


def test_malformed_topic_info_is_warned(session, ros):
    session.feed(device_frame(codec.ID_PUBLISHER, b"\x7d\x00\x40\x00\x00\x00abc"), 1.0)
    assert ros.publishers == []
    assert ros.texts(LOG_WARN)[-1].startswith("Ignoring a malformed frame on topic id 0")


def test_reflashed_device_moves_topic_to_new_id(session, ros, written):
    session.feed(HANDSHAKE, 0.5)
    moved = WHEEL_ENCODER._replace(topic_id=126)
    session.feed(topic_info_frame(codec.ID_PUBLISHER, moved), 1.0)
    assert session.publishers == {126: moved}
    session.feed(device_frame(125, bytes(24)), 1.1)
    assert written[-1] == REQUEST_TOPICS   # the old id is unknown now


def test_split_frames_and_dropped_events(session, ros):
    bad = bytearray(device_frame(codec.ID_LOG, messages.encode_log(LOG_INFO, "x")))
    bad[-1] ^= 0xFF
    data = b"\x00\x13" + bytes(bad) + b"\xff" + HANDSHAKE
    dropped = []
    for i in range(0, len(data), 5):
        dropped += session.feed(data[i:i + 5], 1.0)
    assert ros.publishers == [WHEEL_ENCODER]
    assert {d.reason for d in dropped} == {codec.DROP_GARBAGE, codec.DROP_MESSAGE_CHECKSUM}
    assert session.parser.stats.checksum_errors == 1
    assert session.frames_in == 3


def test_stop_sends_tx_stop(session, written):
    session.stop()
    assert written[-1] == TX_STOP


def test_restart_forgets_partial_frame(session, ros, written):
    session.feed(TIME_REQUEST[:9], 1.0)
    session.start(2.0)
    session.feed(TIME_REQUEST, 2.1)
    assert written == [REQUEST_TOPICS, REQUEST_TOPICS, TIME_REPLY]


# -- config ----------------------------------------------------------------------------------
def test_config_defaults_and_checks():
    c = SerialBridgeConfig()
    assert (c.port, c.baud, c.sync_timeout, c.max_payload) == ("/dev/ttyUSB0", 57600, 15.0, 1024)
    for bad in [dict(baud=0), dict(sync_timeout=0.0), dict(reconnect_interval=float("nan")),
                dict(max_payload=70000), dict(port=""), dict(frame_timeout=-1.0)]:
        with pytest.raises(ConfigError):
            SerialBridgeConfig(**bad)


# -- over a real pty pair --------------------------------------------------------------------
def read_master(fd, n, timeout=PTY_WAIT):
    """Up to ``n`` bytes the host wrote, waiting at most ``timeout`` [s]."""
    out = b""
    while len(out) < n and select.select([fd], [], [], timeout)[0]:
        out += os.read(fd, n - len(out))
    return out


@pytest.fixture
def pty_pair():
    master, slave = os.openpty()
    path = os.ttyname(slave)
    os.close(slave)   # the link opens it by name, as a real port
    yield master, path
    try:
        os.close(master)
    except OSError:
        pass


def test_session_over_pty(pty_pair, ros):
    master, path = pty_pair
    link = SerialLink(path, 57600)
    link.open()
    s = Session(link.write, ros)
    s.start(0.0)
    assert read_master(master, 8) == REQUEST_TOPICS
    os.write(master, HANDSHAKE)
    deadline = time.monotonic() + PTY_WAIT
    while ros.subscribers == [] and time.monotonic() < deadline:
        s.feed(link.read(), 1.0)
    assert ros.subscribers == [MOTOR_PWM]
    assert read_master(master, 16) == TIME_REPLY
    s.send("motor_pwm", bytes(24))
    assert read_master(master, 32) == codec.encode_frame(100, bytes(24))
    s.stop()
    link.flush()
    assert read_master(master, 8) == TX_STOP
    link.close()


def test_link_reports_closed_pty(pty_pair):
    master, path = pty_pair
    link = SerialLink(path, 57600)
    link.open()
    os.close(master)
    with pytest.raises(LinkError):
        for _ in range(100):    # EIO at once on Linux; bounded in case it does not come
            link.read()
    assert not link.is_open


def test_link_notices_vanished_and_replaced_port(tmp_path, pty_pair):
    master, path = pty_pair
    port = str(tmp_path / "ttyFAKE")
    os.symlink(path, port)
    link = SerialLink(port, 57600)
    link.open()
    assert not link.vanished()
    os.remove(port)
    assert link.vanished()
    master2, slave2 = os.openpty()
    try:
        os.symlink(os.ttyname(slave2), port)   # re-plugged: another device node
        assert link.vanished()
    finally:
        os.close(slave2)
        os.close(master2)
        link.close()


def test_open_missing_port_is_link_error(tmp_path):
    link = SerialLink(str(tmp_path / "missing"), 57600)
    with pytest.raises(LinkError, match="cannot open"):
        link.open()
    assert not link.is_open
    with pytest.raises(LinkError):
        link.read()
