"""ROS 1 serialization, by hand, of the few messages the rosserial protocol itself uses.

ROS 1 wire format: little endian, no padding; a string is a uint32 byte count and the UTF-8
bytes; an array is a uint32 element count and the elements. rosserial_msgs is not installable
here, so TopicInfo, Log and RequestParam are written out below (their layouts are fixed by the
protocol and listed in each function).
"""
import collections
import struct

# rosserial_msgs/Log levels
LOG_DEBUG, LOG_INFO, LOG_WARN, LOG_ERROR, LOG_FATAL = 0, 1, 2, 3, 4

TopicInfo = collections.namedtuple("TopicInfo",
                                   "topic_id topic_name message_type md5sum buffer_size")
TopicInfo.__doc__ = """rosserial_msgs/TopicInfo: topic id (uint16), topic name, message type
("pkg/Name"), md5sum (32 hex chars), buffer_size [bytes] of the device's buffer for it."""


class DecodeError(ValueError):
    """A payload is shorter than its layout or holds invalid UTF-8."""


class _Reader:
    def __init__(self, data, what):
        self._data, self._pos, self._what = bytes(data), 0, what

    def take(self, n):
        if self._pos + n > len(self._data):
            raise DecodeError("%s: payload of %d bytes ends at byte %d, %d more needed"
                              % (self._what, len(self._data), self._pos,
                                 self._pos + n - len(self._data)))
        chunk = self._data[self._pos:self._pos + n]
        self._pos += n
        return chunk

    def unpack(self, fmt):
        return struct.unpack(fmt, self.take(struct.calcsize(fmt)))

    def string(self):
        (n,) = self.unpack("<I")
        try:
            return self.take(n).decode("utf-8")
        except UnicodeDecodeError as e:
            raise DecodeError("%s: string is not UTF-8: %s" % (self._what, e))


def _string(s):
    raw = s.encode("utf-8")
    return struct.pack("<I", len(raw)) + raw


def encode_topic_info(info):
    """TopicInfo -> payload: uint16 topic_id, string topic_name, string message_type,
    string md5sum, int32 buffer_size."""
    return (struct.pack("<H", info.topic_id) + _string(info.topic_name)
            + _string(info.message_type) + _string(info.md5sum)
            + struct.pack("<i", info.buffer_size))


def decode_topic_info(payload):
    """Payload -> TopicInfo (raises DecodeError)."""
    r = _Reader(payload, "TopicInfo")
    (topic_id,) = r.unpack("<H")
    name, msg_type, md5 = r.string(), r.string(), r.string()
    (buffer_size,) = r.unpack("<i")
    return TopicInfo(topic_id, name, msg_type, md5, buffer_size)


def encode_log(level, text):
    """rosserial_msgs/Log -> payload: uint8 level, string msg."""
    return struct.pack("<B", level) + _string(text)


def decode_log(payload):
    """Payload -> (level, text) (raises DecodeError)."""
    r = _Reader(payload, "Log")
    (level,) = r.unpack("<B")
    return level, r.string()


def encode_time(sec, nsec):
    """std_msgs/Time -> payload: uint32 sec [s], uint32 nsec [ns]."""
    return struct.pack("<II", sec, nsec)


def decode_time(payload):
    """Payload -> (sec [s], nsec [ns]) (raises DecodeError)."""
    return _Reader(payload, "Time").unpack("<II")


def encode_param_request(name):
    """rosserial_msgs/RequestParam request -> payload: string name."""
    return _string(name)


def decode_param_request(payload):
    """Payload -> parameter name (raises DecodeError)."""
    return _Reader(payload, "RequestParam request").string()


def encode_param_response(ints=(), floats=(), strings=()):
    """rosserial_msgs/RequestParam response -> payload: int32[] ints, float32[] floats,
    string[] strings. Raises ValueError for an int outside int32 or a float outside float32."""
    try:
        return (struct.pack("<I%di" % len(ints), len(ints), *ints)
                + struct.pack("<I%df" % len(floats), len(floats), *floats)
                + struct.pack("<I", len(strings)) + b"".join(_string(s) for s in strings))
    except (struct.error, OverflowError) as e:
        raise ValueError("parameter value does not fit int32/float32: %s" % e)


def decode_param_response(payload):
    """Payload -> (ints, floats, strings) as lists (raises DecodeError)."""
    r = _Reader(payload, "RequestParam response")
    (n,) = r.unpack("<I")
    ints = list(r.unpack("<%di" % n))
    (n,) = r.unpack("<I")
    floats = list(r.unpack("<%df" % n))
    (n,) = r.unpack("<I")
    strings = [r.string() for _ in range(n)]
    return ints, floats, strings
