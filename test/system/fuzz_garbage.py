"""Seeded hostile ROS messages for the fuzz test (issue 10: garbage on every input topic).

``garbage(cls, rng, now_s)`` fills every field of any genpy message class from its slot types:
floats NaN / +-inf / huge / zero / random (one "mode" per message, so some messages are NaN in
every float field), integers at their limits, small and unknown ids, empty / wrong / long strings,
stamps zero / far in the future / in the past / out of order, variable arrays of random sizes
(empty, 1, 5, many) with garbage elements. Fixed-size arrays keep their size (genpy cannot
serialize another one) but get garbage elements. Topic-specific cases (images whose data do not
match height*step, width 0, wrong encodings; camera_info with 0, 5 or 100 distortion terms and a
zero K) come from ``special(cls_name, rng, now_s)``.
"""
import math
import random

import genmsg.msgs
import genpy

FLOAT_MODES = ("nan", "inf", "huge", "mix", "mix", "zero", "sane_future")   # sane_future: finite, future stamps
INT_LIMITS = {"int8": (-2 ** 7, 2 ** 7 - 1), "uint8": (0, 2 ** 8 - 1), "int16": (-2 ** 15, 2 ** 15 - 1),
              "uint16": (0, 2 ** 16 - 1), "int32": (-2 ** 31, 2 ** 31 - 1), "uint32": (0, 2 ** 32 - 1),
              "int64": (-2 ** 63, 2 ** 63 - 1), "uint64": (0, 2 ** 64 - 1), "byte": (-2 ** 7, 2 ** 7 - 1),
              "char": (0, 2 ** 8 - 1)}
HUGE = {"float32": 3.0e38, "float64": 1.0e300}
STRINGS = ("", "garbage", "/wrong/frame", "robot99/base_link", "map", "x" * 2000, "\u00e9\u00e8")
ENCODINGS = ("mono8", "bgr8", "rgb8", "mono16", "16UC1", "32FC1", "yuv422", "", "no_such_encoding")


def _float(kind, mode, rng):
    if mode == "mix":
        mode = rng.choice(("nan", "inf", "huge", "zero", "rand", "rand"))
    if mode == "nan":
        return float("nan")
    if mode == "inf":
        return rng.choice((1.0, -1.0)) * math.inf
    if mode == "huge":
        return rng.choice((1.0, -1.0)) * HUGE[kind]
    if mode == "zero":
        return 0.0
    if mode == "sane_future":
        return rng.uniform(-3.0, 3.0)
    return rng.uniform(-1.0e3, 1.0e3)


def _int(kind, rng):
    lo, hi = INT_LIMITS[kind]
    pick = rng.choice(("lo", "hi", "small", "unknown", "zero", "rand"))
    if pick == "small":                 # a valid-looking id (robot 1..4, landmark ids are small too)
        return max(lo, min(hi, rng.randint(-1, 4)))
    if pick == "unknown":
        return max(lo, min(hi, rng.choice((99, 255, 1000, 12345))))
    return {"lo": lo, "hi": hi, "zero": 0}.get(pick, rng.randint(lo, hi))


def _time(rng, now_s, mode, duration=False):
    pick = rng.choice(("future", "far_future") if mode == "sane_future" else (
        "zero", "future", "far_future", "past", "old", "now"))
    secs = {"zero": 0.0, "future": now_s + rng.uniform(1.0, 1000.0), "far_future": 2.0 ** 31 - 2.0,
            "past": max(0.0, now_s - rng.uniform(0.01, 5.0)), "old": rng.uniform(0.0, 1.0e6),
            "now": now_s}[pick]
    if duration:
        return genpy.Duration.from_sec(rng.choice((-1.0, 1.0)) * secs)
    return genpy.Time.from_sec(secs)


def _value(slot_type, rng, now_s, mode):
    base, is_array, size = genmsg.msgs.parse_type(slot_type)
    if is_array:
        if base in ("uint8", "char"):
            n = size if size is not None else rng.choice((0, 1, 7, 100, 5000))
            return bytes(rng.getrandbits(8) for _ in range(n))
        n = size if size is not None else rng.choice((0, 1, 5, 5, 20))
        return [_value(base, rng, now_s, mode) for _ in range(n)]
    if base in ("float32", "float64"):
        return _float(base, mode, rng)
    if base in INT_LIMITS:
        return _int(base, rng)
    if base == "bool":
        return rng.choice((True, False))
    if base == "string":
        return rng.choice(STRINGS)
    if base == "time":
        return _time(rng, now_s, mode)
    if base == "duration":
        return _time(rng, now_s, mode, duration=True)
    if base == "Header":
        base = "std_msgs/Header"
    return garbage(genpy.message.get_message_class(base), rng, now_s, mode)


def garbage(cls, rng, now_s, mode=None):
    """One message of class ``cls`` with every field hostile; ``mode`` fixes the float mode."""
    mode = mode or rng.choice(FLOAT_MODES)
    msg = cls()
    for name, slot_type in zip(msg.__slots__, msg._slot_types):
        setattr(msg, name, _value(slot_type, rng, now_s, mode))
    return msg


def _image(rng, now_s):
    from sensor_msgs.msg import Image
    msg = garbage(Image, rng, now_s)
    msg.encoding = rng.choice(ENCODINGS)
    shape = rng.choice(("short", "long", "width0", "height0", "step_small", "huge_dims", "real_size_wrong"))
    h, w = rng.randint(1, 48), rng.randint(1, 48)
    msg.height, msg.width, msg.step = h, w, w
    n = h * w
    if shape == "short":
        n = rng.randint(0, max(0, n - 1))
    elif shape == "long":
        n += rng.randint(1, 500)
    elif shape == "width0":
        msg.width, msg.step = 0, 0
    elif shape == "height0":
        msg.height = 0
    elif shape == "step_small":
        msg.step = max(0, w - 1)
    elif shape == "huge_dims":
        msg.height, msg.width, msg.step = 2 ** 31, 2 ** 31, 2 ** 32 - 1
    else:                                 # camera size, right dims, data of the other encoding
        msg.height, msg.width, msg.step, n = 480, 640, 640 * 3, 640 * 480
    msg.data = bytes(rng.getrandbits(8) for _ in range(min(n, 4096))) * (n // 4096 + 1)
    msg.data = msg.data[:n]
    return msg


def _camera_info(rng, now_s):
    from sensor_msgs.msg import CameraInfo
    msg = garbage(CameraInfo, rng, now_s)
    msg.D = [_float("float64", "mix", rng) for _ in range(rng.choice((0, 5, 8, 100)))]
    if rng.random() < 0.3:
        msg.K = [0.0] * 9
    return msg


def _states(rng, now_s, n_fields=11):
    """agv_sim's flat robot-state rows (Float64MultiArray): whole rows of garbage, unknown robot ids."""
    from std_msgs.msg import Float64MultiArray
    msg = garbage(Float64MultiArray, rng, now_s)
    rows = []
    mode = rng.choice(("mix", "mix", "sane_future"))
    for _ in range(rng.choice((1, 2, 4))):
        row = [_float("float64", mode, rng) for _ in range(n_fields)]
        row[0] = float(rng.choice((0, -1, 1, 2, 3, 4, 99, 1.5, 1.0e12)))
        row[1] = rng.choice((0.0, now_s, now_s + 1.0e6, -5.0, float("nan"), 2.0 ** 31))
        rows.extend(row)
    msg.data = rows
    return msg


SPECIAL = {"sensor_msgs/Image": _image, "sensor_msgs/CameraInfo": _camera_info,
           "std_msgs/Float64MultiArray": _states}


def hostile(cls, rng, now_s):
    """The next hostile message for a topic of class ``cls``."""
    make = SPECIAL.get(cls._type)
    if make is not None and rng.random() < 0.8:
        return make(rng, now_s)
    return garbage(cls, rng, now_s)


def make_rng(seed, topic):
    """A generator per (seed, topic): the stream of one topic does not depend on the others."""
    return random.Random("%s:%s" % (seed, topic))
