"""rosserial frames (protocol revision 1, ROS hydro and later): encoder and resynchronising parser.

A frame is ``FF FE lenL lenH lenChk topicL topicH payload[len] msgChk`` with
``lenChk = 255 - (lenL + lenH) % 256`` and
``msgChk = 255 - (topicL + topicH + sum(payload)) % 256``: the covered bytes plus their
checksum byte sum to 255 mod 256. The second byte is the
protocol version (0xFE = revision 1; 0xFF was revision 0, groovy and earlier).

The parser keeps unverified bytes and, when a candidate frame fails a check, discards only its
first byte and looks again from the next one. So a stray 0xFF (``ff ff fe ...``) or a fake
header inside garbage never costs the real frame that follows it.
"""
import collections

SYNC_FLAG = 0xFF
PROTOCOL_VER = 0xFE          # revision 1
HEADER_SIZE = 7              # FF FE lenL lenH lenChk topicL topicH [bytes]
FRAME_OVERHEAD = 8           # header + msgChk [bytes]
MAX_LENGTH = 0xFFFF          # [bytes] largest payload the uint16 length field can describe

# Reserved topic ids (rosserial_msgs/TopicInfo); user topics are numbered from 100.
ID_PUBLISHER = 0
ID_SUBSCRIBER = 1
ID_SERVICE_SERVER = 2        # and 3
ID_SERVICE_CLIENT = 4        # and 5
ID_PARAMETER_REQUEST = 6
ID_LOG = 7
ID_TIME = 10
ID_TX_STOP = 11

Frame = collections.namedtuple("Frame", "topic_id payload")
Frame.__doc__ = "A verified frame: topic id (uint16) and payload (bytes)."

Dropped = collections.namedtuple("Dropped", "reason nbytes")
Dropped.__doc__ = """Bytes the parser threw away: ``reason`` is one of DROP_REASONS, ``nbytes``
the count [bytes] (for a bad frame the frame's declared size, for garbage the skipped run)."""

DROP_LENGTH_CHECKSUM = "length_checksum"    # header with a wrong lenChk
DROP_MESSAGE_CHECKSUM = "message_checksum"  # complete frame with a wrong msgChk
DROP_TOO_LONG = "too_long"                  # declared length above max_payload
DROP_TIMEOUT = "timeout"                    # frame body did not arrive within frame_timeout
DROP_GARBAGE = "garbage"                    # bytes outside any frame
DROP_REASONS = (DROP_LENGTH_CHECKSUM, DROP_MESSAGE_CHECKSUM, DROP_TOO_LONG, DROP_TIMEOUT,
                DROP_GARBAGE)

REQUEST_TOPICS = b"\xff\xfe\x00\x00\xff\x00\x00\xff"  # host -> device: send your TopicInfos
TX_STOP = b"\xff\xfe\x00\x00\xff\x0b\x00\xf4"         # host -> device: host is going away


def checksum(data):
    """rosserial checksum byte of ``data`` (bytes or ints): ``255 - sum % 256``."""
    return 255 - (sum(data) % 256)


def encode_frame(topic_id, payload=b""):
    """Frame bytes for ``payload`` (bytes) on ``topic_id`` (0..65535).

    Raises ValueError for a topic id outside uint16 or a payload longer than 65535 bytes.
    """
    if not 0 <= topic_id <= 0xFFFF:
        raise ValueError("topic id %r outside 0..65535" % (topic_id,))
    payload = bytes(payload)
    n = len(payload)
    if n > MAX_LENGTH:
        raise ValueError("payload of %d bytes does not fit a frame (max %d)" % (n, MAX_LENGTH))
    length = bytes((n & 0xFF, n >> 8))
    topic = bytes((topic_id & 0xFF, topic_id >> 8))
    return (bytes((SYNC_FLAG, PROTOCOL_VER)) + length + bytes((checksum(length),)) + topic
            + payload + bytes((checksum(topic + payload),)))


_WAIT = object()  # _check: the frame is incomplete, its rest may still come

class ParserStats:
    """Counters since the parser was made (plain ints)."""

    def __init__(self):
        self.bytes_in = 0         # [bytes] fed
        self.frames = 0           # verified frames returned
        self.checksum_errors = 0  # frames dropped for a wrong length or message checksum
        self.too_long = 0         # frames dropped for a length above max_payload
        self.timeouts = 0         # frames dropped because their body stopped arriving
        self.garbage_bytes = 0    # [bytes] skipped outside any frame
        self.resyncs = 0          # times a verified frame followed dropped or skipped bytes


class FrameParser:
    """Incremental frame parser: ``feed(bytes, now)`` returns the frames and drops it found.

    ``max_payload`` [bytes] bounds the length a frame may declare (bigger = dropped, so a
    corrupt length never makes the parser wait for kilobytes). ``frame_timeout`` [s] is how long
    a frame whose header is verified may wait for the rest of its bytes before it is dropped
    (a fake header in garbage must not hold up the frames behind it on a quiet link).
    """

    def __init__(self, max_payload=1024, frame_timeout=0.5):
        if not 0 <= max_payload <= MAX_LENGTH:
            raise ValueError("max_payload %r outside 0..%d" % (max_payload, MAX_LENGTH))
        self.max_payload = int(max_payload)       # [bytes]
        self.frame_timeout = float(frame_timeout)  # [s]
        self.stats = ParserStats()
        self._buf = bytearray()
        self._waiting_since = None  # [s] since when the frame at the buffer head waits for bytes
        self._lost = False          # bytes were dropped since the last verified frame

    def reset(self):
        """Forget buffered bytes (a new connection); the counters stay."""
        self._buf = bytearray()
        self._waiting_since = None
        self._lost = False

    @property
    def buffered(self):
        """[bytes] held back, waiting for the rest of a possible frame."""
        return len(self._buf)

    def feed(self, data, now):
        """Add ``data`` (bytes) received at ``now`` [s]; return a list of Frame and Dropped in
        stream order. Call it with ``b""`` now and then so a stalled frame can time out."""
        self._buf += data
        self.stats.bytes_in += len(data)
        buf, out = self._buf, []
        pos, garbage = 0, 0
        while True:
            start = buf.find(SYNC_FLAG, pos)
            skip = (len(buf) if start < 0 else start) - pos
            if skip:
                garbage += skip
                pos += skip
                self._lost = True
                self._waiting_since = None
            if start < 0 or pos + 1 >= len(buf):
                break
            if buf[pos + 1] != PROTOCOL_VER:
                garbage += 1   # a stray 0xFF: the next byte may be the real start
                pos += 1
                self._lost = True
                continue
            if pos + 5 > len(buf):
                break          # header incomplete: the next bytes decide
            length = buf[pos + 2] | (buf[pos + 3] << 8)
            drop = self._check(buf, pos, length, now)
            if drop is _WAIT:
                break          # wait for the rest of the frame
            if garbage:
                out.append(Dropped(DROP_GARBAGE, garbage))
                self.stats.garbage_bytes += garbage
                garbage = 0
            self._waiting_since = None
            if drop is not None:
                out.append(drop)
                pos += 1       # look for a real frame from the next byte on
                self._lost = True
                continue
            topic_id = buf[pos + 5] | (buf[pos + 6] << 8)
            out.append(Frame(topic_id, bytes(buf[pos + HEADER_SIZE:pos + HEADER_SIZE + length])))
            pos += FRAME_OVERHEAD + length
            self.stats.frames += 1
            if self._lost:
                self.stats.resyncs += 1
                self._lost = False
        if garbage:
            out.append(Dropped(DROP_GARBAGE, garbage))
            self.stats.garbage_bytes += garbage
        del buf[:pos]
        return out

    def _check(self, buf, pos, length, now):
        """The frame of payload ``length`` whose header starts at ``pos``: None when it is
        whole and valid, a Dropped (counted) when it is bad, _WAIT while its rest may still
        come within frame_timeout."""
        if (buf[pos + 2] + buf[pos + 3] + buf[pos + 4]) % 256 != 255:
            self.stats.checksum_errors += 1
            return Dropped(DROP_LENGTH_CHECKSUM, FRAME_OVERHEAD + length)
        if length > self.max_payload:
            self.stats.too_long += 1
            return Dropped(DROP_TOO_LONG, FRAME_OVERHEAD + length)
        if pos + FRAME_OVERHEAD + length > len(buf):
            if self._waiting_since is None:
                self._waiting_since = now
            if now - self._waiting_since <= self.frame_timeout:
                return _WAIT
            self.stats.timeouts += 1
            return Dropped(DROP_TIMEOUT, FRAME_OVERHEAD + length)
        if sum(buf[pos + 5:pos + FRAME_OVERHEAD + length]) % 256 != 255:
            self.stats.checksum_errors += 1
            return Dropped(DROP_MESSAGE_CHECKSUM, FRAME_OVERHEAD + length)
        return None
