"""rosserial "rev 1" serial protocol, host side, without ROS (FIRMWARE.md, rosserial protocol).

Frame: ``0xFF 0xFE len_lo len_hi len_chk topic_lo topic_hi payload[len] msg_chk`` with
``len_chk = 255 - (len_lo + len_hi) % 256`` and ``msg_chk = 255 - (topic_lo + topic_hi + sum(payload)) % 256``.
Payloads are ROS1-serialised, little-endian. This module frames and parses bytes and packs the
reserved messages (TopicInfo, Log, Time, RequestParam); user messages are serialised by genpy.
"""
import struct
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

SYNC_FLAG = 0xFF
PROTOCOL_VER = 0xFE          # rev 1 (hydro .. noetic); 0xFF is the groovy-era rev 0
MAX_PAYLOAD_BYTES = 32767    # the host packs the length as a signed int16

ID_PUBLISHER = 0
ID_SUBSCRIBER = 1
ID_SERVICE_SERVER = 2
ID_SERVICE_CLIENT = 4
ID_PARAMETER_REQUEST = 6
ID_LOG = 7
ID_TIME = 10
ID_TX_STOP = 11
FIRST_USER_ID = 100

LOG_DEBUG, LOG_INFO, LOG_WARN, LOG_ERROR, LOG_FATAL = range(5)


class ProtocolError(ValueError):
    """A payload that does not decode as the message it claims to be."""


def checksum(data: bytes) -> int:
    """255 - (sum of bytes) % 256: the length and message checksum of a frame."""
    return 255 - (sum(data) % 256)


def frame(topic_id: int, payload: bytes = b"") -> bytes:
    """One complete frame for ``topic_id`` carrying ``payload``."""
    if len(payload) > MAX_PAYLOAD_BYTES:
        raise ValueError("payload of %d bytes exceeds %d" % (len(payload), MAX_PAYLOAD_BYTES))
    length = struct.pack("<h", len(payload))
    topic = struct.pack("<H", topic_id)
    return bytes([SYNC_FLAG, PROTOCOL_VER]) + length + bytes([checksum(length)]) + topic + payload + \
        bytes([checksum(topic + payload)])


TOPIC_REQUEST = frame(ID_PUBLISHER)   # ff fe 00 00 ff 00 00 ff
TX_STOP = frame(ID_TX_STOP)           # ff fe 00 00 ff 0b 00 f4


@dataclass
class ParserCounters:
    """Why bytes were thrown away, for diagnostics."""

    frames: int = 0
    bad_version: int = 0
    bad_length_checksum: int = 0
    bad_message_checksum: int = 0
    too_long: int = 0
    timeouts: int = 0
    skipped_bytes: int = 0

    def rejected(self) -> int:
        """Frames dropped for any reason."""
        return self.bad_version + self.bad_length_checksum + self.bad_message_checksum + self.too_long + \
            self.timeouts


@dataclass
class FrameParser:
    """Byte-wise state machine of the rosserial frame (host side).

    ``max_payload_bytes`` caps a frame; ``frame_timeout_s`` is the longest a frame may take from
    its first 0xFF (the host's serial timeout). Bad frames are dropped and counted, never raised.
    """

    max_payload_bytes: int = MAX_PAYLOAD_BYTES
    frame_timeout_s: float = 5.0
    counters: ParserCounters = field(default_factory=ParserCounters)
    _buf: bytearray = field(default_factory=bytearray)
    _started_s: float = 0.0
    _last_reject: str = ""

    def feed(self, data: bytes, now_s: float = 0.0) -> List[Tuple[int, bytes]]:
        """Consumes ``data`` (received at ``now_s``, s); returns the complete (topic_id, payload) frames."""
        out = []
        if self._buf and now_s - self._started_s > self.frame_timeout_s:
            self._reject("timeouts")
        for b in data:
            got = self._byte(b, now_s)
            if got is not None:
                out.append(got)
        return out

    def pop_reject(self) -> str:
        """Name of the last rejection since the previous call ('' if none): for log lines."""
        r, self._last_reject = self._last_reject, ""
        return r

    def _reject(self, reason: str) -> None:
        setattr(self.counters, reason, getattr(self.counters, reason) + 1)
        self._last_reject = reason
        self._buf.clear()

    def _byte(self, b: int, now_s: float) -> Optional[Tuple[int, bytes]]:
        buf = self._buf
        if not buf:
            if b == SYNC_FLAG:
                buf.append(b)
                self._started_s = now_s
            else:
                self.counters.skipped_bytes += 1
            return None
        buf.append(b)
        n = len(buf)
        if n == 2 and b != PROTOCOL_VER:
            self._reject("bad_version")
            if b == SYNC_FLAG:  # could be the start of the next frame
                buf.append(b)
                self._started_s = now_s
            return None
        if n == 5:
            if (buf[2] + buf[3] + buf[4]) % 256 != 255:
                self._reject("bad_length_checksum")
            elif self._length() > self.max_payload_bytes:
                self._reject("too_long")
            return None
        if n < 8 or n < 8 + self._length():
            return None
        body = bytes(buf[5:-1])
        if (sum(body) + buf[-1]) % 256 != 255:
            self._reject("bad_message_checksum")
            return None
        buf.clear()
        self.counters.frames += 1
        return struct.unpack("<H", body[:2])[0], body[2:]

    def _length(self) -> int:
        return self._buf[2] | (self._buf[3] << 8)


def _read_string(payload: bytes, offset: int) -> Tuple[str, int]:
    if offset + 4 > len(payload):
        raise ProtocolError("string length beyond payload")
    (n,) = struct.unpack_from("<I", payload, offset)
    end = offset + 4 + n
    if end > len(payload):
        raise ProtocolError("string of %d bytes beyond payload" % n)
    return payload[offset + 4:end].decode("utf-8", "replace"), end


def _pack_string(s: str) -> bytes:
    raw = s.encode("utf-8")
    return struct.pack("<I", len(raw)) + raw


@dataclass
class TopicInfo:
    """rosserial_msgs/TopicInfo: how the device announces an endpoint."""

    topic_id: int
    topic_name: str
    message_type: str
    md5sum: str
    buffer_size: int

    @classmethod
    def decode(cls, payload: bytes) -> "TopicInfo":
        """Parses a TopicInfo payload; raises ProtocolError when malformed."""
        if len(payload) < 2:
            raise ProtocolError("TopicInfo shorter than its id")
        (tid,) = struct.unpack_from("<H", payload, 0)
        name, o = _read_string(payload, 2)
        mtype, o = _read_string(payload, o)
        md5, o = _read_string(payload, o)
        if o + 4 != len(payload):
            raise ProtocolError("TopicInfo of %d bytes, expected %d" % (len(payload), o + 4))
        (size,) = struct.unpack_from("<i", payload, o)
        return cls(tid, name, mtype, md5, size)

    def encode(self) -> bytes:
        """Serialises (the device side; used by tests and emulators)."""
        return struct.pack("<H", self.topic_id) + _pack_string(self.topic_name) + \
            _pack_string(self.message_type) + _pack_string(self.md5sum) + struct.pack("<i", self.buffer_size)


def decode_log(payload: bytes) -> Tuple[int, str]:
    """rosserial_msgs/Log -> (level 0..4, text)."""
    if len(payload) < 5:
        raise ProtocolError("Log shorter than 5 bytes")
    text, o = _read_string(payload, 1)
    if o != len(payload):
        raise ProtocolError("Log with %d trailing bytes" % (len(payload) - o))
    return payload[0], text


def encode_log(level: int, text: str) -> bytes:
    """rosserial_msgs/Log payload (device side; tests)."""
    return bytes([level]) + _pack_string(text)


def encode_time(sec: int, nsec: int) -> bytes:
    """std_msgs/Time payload: uint32 sec, uint32 nsec."""
    return struct.pack("<II", sec, nsec)


def decode_time(payload: bytes) -> Tuple[int, int]:
    """std_msgs/Time payload -> (sec, nsec)."""
    if len(payload) != 8:
        raise ProtocolError("Time of %d bytes, expected 8" % len(payload))
    return struct.unpack("<II", payload)


def decode_param_request(payload: bytes) -> str:
    """rosserial_msgs/RequestParam request: string name."""
    name, o = _read_string(payload, 0)
    if o != len(payload):
        raise ProtocolError("RequestParam with trailing bytes")
    return name


def encode_param_request(name: str) -> bytes:
    """RequestParam request payload (device side; tests)."""
    return _pack_string(name)


def encode_param_response(value: Any) -> bytes:
    """RequestParamResponse for a parameter value: int32[] ints, float32[] floats, string[] strings.

    bool/int go to ints, float to floats, str to strings; a scalar is a 1-element list; a list must
    be of one type. Raises ValueError for dicts, mixed or empty-typed values (the host then sends
    nothing and the device times out).
    """
    values = list(value) if isinstance(value, (list, tuple)) else [value]
    kinds = {_param_kind(v) for v in values}
    if len(kinds) > 1:
        raise ValueError("mixed-type list")
    kind = kinds.pop() if kinds else "ints"
    ints = [int(v) for v in values] if kind == "ints" else []
    floats = [float(v) for v in values] if kind == "floats" else []
    strings = [str(v) for v in values] if kind == "strings" else []
    out = struct.pack("<I", len(ints)) + b"".join(struct.pack("<i", i) for i in ints)
    out += struct.pack("<I", len(floats)) + b"".join(struct.pack("<f", f) for f in floats)
    out += struct.pack("<I", len(strings)) + b"".join(_pack_string(s) for s in strings)
    return out


def decode_param_response(payload: bytes) -> Dict[str, list]:
    """RequestParamResponse payload -> {'ints': [...], 'floats': [...], 'strings': [...]} (tests)."""
    (n,) = struct.unpack_from("<I", payload, 0)
    ints = list(struct.unpack_from("<%di" % n, payload, 4))
    o = 4 + 4 * n
    (n,) = struct.unpack_from("<I", payload, o)
    floats = list(struct.unpack_from("<%df" % n, payload, o + 4))
    o += 4 + 4 * n
    (n,) = struct.unpack_from("<I", payload, o)
    strings, o = [], o + 4
    for _ in range(n):
        s, o = _read_string(payload, o)
        strings.append(s)
    return {"ints": ints, "floats": floats, "strings": strings}


def _param_kind(v: Any) -> str:
    if isinstance(v, bool) or isinstance(v, int):
        return "ints"
    if isinstance(v, float):
        return "floats"
    if isinstance(v, str):
        return "strings"
    raise ValueError("unsupported parameter type %s" % type(v).__name__)
