"""rosserial framing, parser state machine (incl. corrupt frames) and reserved-message packing."""
import struct

import pytest

from rotating_platform_arduino import rosserial_protocol as rp


def test_reserved_frames_match_the_protocol_bytes():
    assert rp.TOPIC_REQUEST == bytes.fromhex("fffe0000ff0000ff")
    assert rp.TX_STOP == bytes.fromhex("fffe0000ff0b00f4")


def test_frame_checksums():
    f = rp.frame(125, struct.pack("<f", 0.5))
    assert f[:2] == b"\xff\xfe" and f[2:4] == b"\x04\x00" and f[4] == 255 - 4
    assert f[5:7] == b"\x7d\x00"
    assert (sum(f[5:]) % 256) == 255      # topic + payload + msg_chk
    assert (sum(f[2:5]) % 256) == 255     # len + len_chk


def test_parser_roundtrip_byte_by_byte_and_across_garbage():
    frames = [(125, struct.pack("<f", 1.25)), (rp.ID_LOG, rp.encode_log(2, "hello")), (rp.ID_TIME, b"")]
    stream = b"\x00\x13garbage" + b"".join(rp.frame(t, p) for t, p in frames) + b"\x01"
    parser = rp.FrameParser()
    got = []
    for b in stream:
        got += parser.feed(bytes([b]), 0.0)
    assert got == frames
    assert parser.counters.frames == 3 and parser.counters.rejected() == 0
    assert parser.counters.skipped_bytes == len(b"\x00\x13garbage") + 1


def test_bad_message_checksum_dropped_and_counted_then_next_frame_ok():
    bad = bytearray(rp.frame(125, b"\x01\x02\x03\x04"))
    bad[-1] ^= 0x55
    good = rp.frame(126, b"\x09")
    parser = rp.FrameParser()
    assert parser.feed(bytes(bad) + good) == [(126, b"\x09")]
    assert parser.counters.bad_message_checksum == 1


def test_bad_length_checksum_and_bad_version():
    bad_len = bytearray(rp.frame(125, b"\x01\x02"))
    bad_len[4] ^= 0x01
    parser = rp.FrameParser()
    # the payload bytes of the broken frame are then skipped as garbage, the next frame is found
    out = parser.feed(bytes(bad_len) + rp.frame(100, b"\x07"))
    assert out == [(100, b"\x07")]
    assert parser.counters.bad_length_checksum == 1
    assert parser.pop_reject() == "bad_length_checksum" and parser.pop_reject() == ""
    old = b"\xff\xfd" + rp.frame(101, b"\x01")[2:]  # groovy-era version byte; no other 0xff inside
    assert parser.feed(old + rp.frame(102, b"")) == [(102, b"")]
    assert parser.counters.bad_version == 1


def test_ff_ff_version_byte_restarts_on_second_ff():
    parser = rp.FrameParser()
    assert parser.feed(b"\xff" + rp.frame(103, b"\x01")) == [(103, b"\x01")]
    assert parser.counters.bad_version == 1


def test_too_long_and_timeout():
    parser = rp.FrameParser(max_payload_bytes=8, frame_timeout_s=5.0)
    assert parser.feed(rp.frame(125, bytes(9)) + rp.frame(125, bytes(8))) == [(125, bytes(8))]
    assert parser.counters.too_long == 1
    half = rp.frame(125, b"\x01\x02")[:6]
    assert parser.feed(half, now_s=0.0) == []
    assert parser.feed(rp.frame(7, rp.encode_log(1, "x")), now_s=6.0) == [(7, rp.encode_log(1, "x"))]
    assert parser.counters.timeouts == 1


def test_frame_rejects_oversize_payload():
    with pytest.raises(ValueError):
        rp.frame(125, bytes(rp.MAX_PAYLOAD_BYTES + 1))


def test_topic_info_roundtrip_and_malformed():
    ti = rp.TopicInfo(125, "platform/angle", "std_msgs/Float32", "73fcbf46b49191e672908e50842a83d4", 160)
    raw = ti.encode()
    assert raw[:2] == b"\x7d\x00" and raw[-4:] == struct.pack("<i", 160)
    assert rp.TopicInfo.decode(raw) == ti
    with pytest.raises(rp.ProtocolError):
        rp.TopicInfo.decode(raw[:-1])
    with pytest.raises(rp.ProtocolError):
        rp.TopicInfo.decode(raw[:10])
    with pytest.raises(rp.ProtocolError):
        rp.TopicInfo.decode(raw + b"\x00")


def test_log_time_param_request():
    assert rp.decode_log(rp.encode_log(3, "AX-12A id 1 not responding")) == (3, "AX-12A id 1 not responding")
    with pytest.raises(rp.ProtocolError):
        rp.decode_log(b"\x01\x05\x00\x00\x00ab")
    assert rp.encode_time(7, 500) == b"\x07\x00\x00\x00\xf4\x01\x00\x00"
    assert rp.decode_time(rp.encode_time(123456, 999999999)) == (123456, 999999999)
    with pytest.raises(rp.ProtocolError):
        rp.decode_time(b"\x00" * 7)
    name = "robot/servo/max_speed_rad_s"
    assert rp.decode_param_request(rp.encode_param_request(name)) == name


@pytest.mark.parametrize("value, expected", [
    (3.0, {"ints": [], "floats": [3.0], "strings": []}),
    (7, {"ints": [7], "floats": [], "strings": []}),
    (True, {"ints": [1], "floats": [], "strings": []}),
    ("abc", {"ints": [], "floats": [], "strings": ["abc"]}),
    ([1, 2, -3], {"ints": [1, 2, -3], "floats": [], "strings": []}),
    ([0.5, 0.25], {"ints": [], "floats": [0.5, 0.25], "strings": []}),
])
def test_param_response(value, expected):
    raw = rp.encode_param_response(value)
    assert rp.decode_param_response(raw) == expected


def test_param_response_float_wire_bytes():
    assert rp.encode_param_response(3.0) == bytes.fromhex("00000000" "01000000" "00004040" "00000000")


@pytest.mark.parametrize("value", [{"a": 1}, [1, 2.0], [1, "x"], None])
def test_param_response_rejects_unsendable(value):
    with pytest.raises(ValueError):
        rp.encode_param_response(value)
