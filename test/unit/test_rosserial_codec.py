"""rosserial frames and protocol messages against golden bytes (traced from the real rosserial)
and hand serialization; parser resynchronisation, with hypothesis for random frames/garbage."""
import struct

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
import pytest

from autocharge.rosserial import codec, messages
from autocharge.rosserial.codec import Dropped, Frame, FrameParser

T0 = 100.0  # [s] any time; the parser only compares differences

# Golden frames (notes: traced between rosserial_python and a ros_lib device).
REQUEST_TOPICS = bytes.fromhex("ff fe 00 00 ff 00 00 ff")
TX_STOP = bytes.fromhex("ff fe 00 00 ff 0b 00 f4")
TIME_REQUEST = bytes.fromhex("ff fe 08 00 f7 0a 00") + bytes(8) + bytes.fromhex("f5")

VECTOR3_MD5 = "4a842b65f413084dc2b10fb484ea7f17"
WHEEL_ENCODER = messages.TopicInfo(125, "wheel_encoder", "geometry_msgs/Vector3", VECTOR3_MD5,
                                   280)
# Its payload by hand: uint16 id, three uint32-length strings, int32 buffer size.
WHEEL_ENCODER_PAYLOAD = (b"\x7d\x00"
                         + b"\x0d\x00\x00\x00" + b"wheel_encoder"
                         + b"\x15\x00\x00\x00" + b"geometry_msgs/Vector3"
                         + b"\x20\x00\x00\x00" + VECTOR3_MD5.encode()
                         + b"\x18\x01\x00\x00")


def parse_all(data, parser=None, now=T0):
    parser = parser or FrameParser()
    events = parser.feed(data, now)
    return ([e for e in events if isinstance(e, Frame)],
            [e for e in events if isinstance(e, Dropped)])


# -- golden frames ---------------------------------------------------------------------------
def test_request_topics_golden():
    assert codec.encode_frame(codec.ID_PUBLISHER, b"") == REQUEST_TOPICS
    assert codec.REQUEST_TOPICS == REQUEST_TOPICS


def test_tx_stop_golden():
    assert codec.encode_frame(codec.ID_TX_STOP, b"") == TX_STOP
    assert codec.TX_STOP == TX_STOP


def test_time_request_golden():
    assert codec.encode_frame(codec.ID_TIME, messages.encode_time(0, 0)) == TIME_REQUEST
    frames, dropped = parse_all(TIME_REQUEST)
    assert frames == [Frame(10, bytes(8))] and dropped == []


def test_topic_info_golden_round_trip():
    assert messages.encode_topic_info(WHEEL_ENCODER) == WHEEL_ENCODER_PAYLOAD
    assert messages.decode_topic_info(WHEEL_ENCODER_PAYLOAD) == WHEEL_ENCODER
    frame = codec.encode_frame(codec.ID_PUBLISHER, WHEEL_ENCODER_PAYLOAD)
    n = len(WHEEL_ENCODER_PAYLOAD)  # 2 + 17 + 25 + 36 + 4 = 84
    assert n == 84
    # header by hand: 84 = 0x54, lenChk = 255 - 84 = 171 = 0xab, topic 0
    assert frame[:7] == bytes.fromhex("ff fe 54 00 ab 00 00")
    assert frame[-1] == 255 - sum(WHEEL_ENCODER_PAYLOAD) % 256
    frames, _ = parse_all(frame)
    assert messages.decode_topic_info(frames[0].payload) == WHEEL_ENCODER


def test_checksums_by_hand():
    # 300-byte payload of 0x01 on topic 0x0164 (356): len 0x012c -> lenChk 255 - (0x2c + 1) = 0xd2
    frame = codec.encode_frame(356, b"\x01" * 300)
    assert frame[:7] == bytes.fromhex("ff fe 2c 01 d2 64 01")
    assert frame[-1] == 255 - (0x64 + 0x01 + 300) % 256
    assert len(frame) == 308


def test_encode_rejects_out_of_range():
    with pytest.raises(ValueError):
        codec.encode_frame(70000, b"")
    with pytest.raises(ValueError):
        codec.encode_frame(-1, b"")
    with pytest.raises(ValueError):
        codec.encode_frame(125, bytes(65536))


# -- protocol messages by hand ---------------------------------------------------------------
def test_log_by_hand():
    payload = messages.encode_log(messages.LOG_WARN, "low battery")
    assert payload == b"\x02" + b"\x0b\x00\x00\x00" + b"low battery"
    assert messages.decode_log(payload) == (2, "low battery")


def test_time_by_hand():
    payload = messages.encode_time(1700000000, 123456789)
    assert payload == bytes.fromhex("00f15365") + bytes.fromhex("15cd5b07")
    assert messages.decode_time(payload) == (1700000000, 123456789)


def test_param_request_by_hand():
    payload = messages.encode_param_request("~gains")
    assert payload == b"\x06\x00\x00\x00~gains"
    assert messages.decode_param_request(payload) == "~gains"


def test_param_response_by_hand():
    payload = messages.encode_param_response(ints=[1, -2], floats=[0.5], strings=["ab"])
    assert payload == (b"\x02\x00\x00\x00" + b"\x01\x00\x00\x00" + b"\xfe\xff\xff\xff"
                       + b"\x01\x00\x00\x00" + b"\x00\x00\x00\x3f"
                       + b"\x01\x00\x00\x00" + b"\x02\x00\x00\x00ab")
    assert messages.decode_param_response(payload) == ([1, -2], [0.5], ["ab"])
    assert messages.encode_param_response() == bytes(12)


def test_param_response_out_of_range_is_value_error():
    with pytest.raises(ValueError):
        messages.encode_param_response(ints=[2 ** 31])
    with pytest.raises(ValueError):
        messages.encode_param_response(floats=[1e39])


@pytest.mark.parametrize("decode, payload", [
    (messages.decode_topic_info, WHEEL_ENCODER_PAYLOAD[:-1]),
    (messages.decode_topic_info, b"\x7d\x00\xff\xff\xff\x7f"),   # string longer than payload
    (messages.decode_log, b"\x01\x05\x00\x00\x00abc"),
    (messages.decode_log, b"\x01\x02\x00\x00\x00\xff\xfe"),      # not UTF-8
    (messages.decode_time, bytes(7)),
    (messages.decode_param_response, b"\x05\x00\x00\x00\x01"),
])
def test_truncated_payload_is_decode_error(decode, payload):
    with pytest.raises(messages.DecodeError):
        decode(payload)


# -- parser ----------------------------------------------------------------------------------
def test_stray_ff_before_frame_loses_nothing():
    # The real host reads the byte after a stray 0xFF as the version and loses this frame.
    frames, dropped = parse_all(b"\xff" + TIME_REQUEST)
    assert frames == [Frame(10, bytes(8))]
    assert dropped == [Dropped(codec.DROP_GARBAGE, 1)]


def test_byte_by_byte():
    parser = FrameParser()
    data = REQUEST_TOPICS + TIME_REQUEST
    frames = []
    for i in range(len(data)):
        frames += [e for e in parser.feed(data[i:i + 1], T0) if isinstance(e, Frame)]
    assert frames == [Frame(0, b""), Frame(10, bytes(8))]
    assert parser.buffered == 0


def test_bad_message_checksum_dropped_and_next_frame_kept():
    bad = bytearray(codec.encode_frame(125, b"abcdef"))
    bad[-1] ^= 0x01
    parser = FrameParser()
    frames, dropped = parse_all(bytes(bad) + TIME_REQUEST, parser)
    assert frames == [Frame(10, bytes(8))]
    assert dropped[0] == Dropped(codec.DROP_MESSAGE_CHECKSUM, 14)
    assert parser.stats.checksum_errors == 1 and parser.stats.resyncs == 1


def test_bad_length_checksum_dropped():
    parser = FrameParser()
    frames, dropped = parse_all(bytes.fromhex("ff fe 08 00 f6") + TIME_REQUEST, parser)
    assert frames == [Frame(10, bytes(8))]
    assert dropped[0].reason == codec.DROP_LENGTH_CHECKSUM
    assert parser.stats.checksum_errors == 1


def test_fake_header_in_garbage_does_not_swallow_next_frame():
    # "ff fe 10 00 ef" is a valid header for 16 bytes; the real frame lies inside those bytes.
    garbage = bytes.fromhex("ff fe 10 00 ef") + b"abc"
    frame = codec.encode_frame(125, struct.pack("<3d", 1.0, 2.0, 3.0))
    frames, dropped = parse_all(garbage + frame)
    assert frames == [Frame(125, struct.pack("<3d", 1.0, 2.0, 3.0))]
    assert Dropped(codec.DROP_MESSAGE_CHECKSUM, 24) in dropped


def test_too_long_dropped_without_waiting():
    parser = FrameParser(max_payload=64)
    # 0x0100 = 256 bytes declared, lenChk 255 - 1 = 0xfe
    frames, dropped = parse_all(bytes.fromhex("ff fe 00 01 fe 7d 00") + TIME_REQUEST, parser)
    assert frames == [Frame(10, bytes(8))]
    assert dropped[0] == Dropped(codec.DROP_TOO_LONG, 264)
    assert parser.stats.too_long == 1


def test_stalled_frame_times_out():
    parser = FrameParser(frame_timeout=0.5)
    # a fake header for 100 bytes, then the link goes quiet after one real frame
    assert parse_all(bytes.fromhex("ff fe 64 00 9b 00") + TIME_REQUEST, parser, T0) == ([], [])
    assert parse_all(b"", parser, T0 + 0.4) == ([], [])          # still waiting
    frames, dropped = parse_all(b"", parser, T0 + 0.6)
    assert frames == [Frame(10, bytes(8))]
    assert dropped[0] == Dropped(codec.DROP_TIMEOUT, 108)
    assert parser.stats.timeouts == 1


def test_slow_frame_within_timeout_is_kept():
    parser = FrameParser(frame_timeout=0.5)
    frame = codec.encode_frame(125, bytes(range(40)))
    assert parse_all(frame[:20], parser, T0) == ([], [])
    frames, dropped = parse_all(frame[20:], parser, T0 + 0.45)
    assert frames == [Frame(125, bytes(range(40)))] and dropped == []


def test_revision_0_header_is_not_a_frame():
    # groovy's "ff ff" sync is not accepted as revision 1
    parser = FrameParser()
    frames, dropped = parse_all(bytes.fromhex("ff ff 00 00 ff 00 00 ff"), parser)
    assert frames == []
    assert sum(d.nbytes for d in dropped) == 7
    assert parser.buffered == 1   # the last 0xFF may still start a frame


# -- hypothesis ------------------------------------------------------------------------------
MAX_PAYLOAD = 300  # [bytes] parser bound used in the property tests

frames_st = st.lists(st.tuples(st.integers(0, 0xFFFF), st.binary(max_size=MAX_PAYLOAD)),
                     max_size=8)
# Garbage without the version byte 0xFE cannot form a header, so it may never cost a frame;
# it may contain 0xFF (stray sync bytes right before a frame are the interesting case).
garbage_st = st.binary(max_size=40).map(lambda b: b.replace(b"\xfe", b"\xfd"))


def chunked(data, cuts):
    points = sorted({c % (len(data) + 1) for c in cuts})
    edges = [0] + points + [len(data)]
    return [data[a:b] for a, b in zip(edges, edges[1:])]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(frames=frames_st, cuts=st.lists(st.integers(0, 10000), max_size=20))
def test_frames_round_trip_in_random_chunks(frames, cuts):
    data = b"".join(codec.encode_frame(t, p) for t, p in frames)
    parser = FrameParser(max_payload=MAX_PAYLOAD)
    got = []
    for chunk in chunked(data, cuts):
        got += parser.feed(chunk, T0)
    assert got == [Frame(t, p) for t, p in frames]
    assert parser.buffered == 0


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(frames=frames_st, garbage=st.lists(garbage_st, min_size=9, max_size=9),
       cuts=st.lists(st.integers(0, 10000), max_size=20))
def test_frames_survive_interleaved_garbage(frames, garbage, cuts):
    data = garbage[0] + b"".join(codec.encode_frame(t, p) + garbage[i + 1]
                                 for i, (t, p) in enumerate(frames))
    parser = FrameParser(max_payload=MAX_PAYLOAD)
    got = []
    for chunk in chunked(data, cuts):
        got += [e for e in parser.feed(chunk, T0) if isinstance(e, Frame)]
    assert got == [Frame(t, p) for t, p in frames]
    junk = sum(len(g) for g in garbage[:len(frames) + 1])
    assert parser.stats.garbage_bytes <= junk


@settings(max_examples=500, deadline=None)
@given(data=st.binary(max_size=2000), cuts=st.lists(st.integers(0, 10000), max_size=20),
       step=st.floats(0.0, 1.0))
def test_random_bytes_never_yield_a_bad_frame(data, cuts, step):
    parser = FrameParser(max_payload=MAX_PAYLOAD, frame_timeout=0.5)
    now = T0
    for chunk in chunked(data, cuts):
        now += step
        for e in parser.feed(chunk, now):
            if isinstance(e, Frame):
                # a frame is only ever a verbatim, checksum-correct piece of the input
                assert codec.encode_frame(e.topic_id, e.payload) in data
                assert len(e.payload) <= MAX_PAYLOAD
            else:
                assert e.reason in codec.DROP_REASONS and e.nbytes > 0
    assert parser.buffered <= len(data)


# The firmware's parser had two weaknesses here (a 16-bit skip counter that wrapped for
# declared lengths 0xfffe/0xffff, and noise lengths that swallowed the frames behind them);
# the host parser keeps every unverified byte and rescans, so it has neither.
@pytest.mark.parametrize("length", [0xFFFD, 0xFFFE, 0xFFFF])
def test_uint16_edge_lengths_are_too_long_at_once(length):
    header = bytes([0xFF, 0xFE, length & 0xFF, length >> 8])
    header += bytes([codec.checksum(header[2:4])]) + b"\x64\x00"
    frames, dropped = parse_all(header + TIME_REQUEST)
    assert frames == [Frame(10, bytes(8))]
    assert dropped[0] == Dropped(codec.DROP_TOO_LONG, length + 8)  # no wrap: 65541..65543


def test_noise_length_on_a_busy_link_loses_no_frame():
    # a noise header for 1000 bytes (lenChk 255 - (0xe8 + 0x03) = 0x14), then 40 frames of
    # 32 bytes back to back in 64-byte reads: the parser waits until 1008 bytes are in, finds
    # the message checksum wrong, rescans from the byte after the 0xff and finds all 40
    parser = FrameParser(max_payload=1024, frame_timeout=0.5)
    frames = [codec.encode_frame(125, struct.pack("<3d", i, -i, 0.5)) for i in range(40)]
    stream = bytes.fromhex("ff fe e8 03 14 7d 00") + b"".join(frames)
    got, dropped = [], []
    for i in range(0, len(stream), 64):
        f, d = parse_all(stream[i:i + 64], parser, T0 + i * 1.7e-4)  # 57600 baud
        got += f
        dropped += d
    assert got == [Frame(125, struct.pack("<3d", i, -i, 0.5)) for i in range(40)]
    assert dropped[0].reason == codec.DROP_MESSAGE_CHECKSUM and dropped[0].nbytes == 1008
