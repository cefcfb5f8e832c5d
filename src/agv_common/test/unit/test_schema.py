"""agv_common.schema: undeclared keys are refused with the nearest declared name."""
import math
from dataclasses import dataclass, field

import pytest

from agv_common import config, schema
from agv_common.config import ConfigError
from agv_common.schema import ParamError, key_tree, reject_unknown, unknown_keys


@dataclass(frozen=True)
class Gains:
    kp: float = 1.0
    ki: float = 0.0


@dataclass(frozen=True)
class Params:
    gate_chi2: float = 9.0
    tick_rate_hz: float = 10.0
    pid: Gains = field(default_factory=Gains)


def test_key_tree_has_sections_and_extras():
    assert key_tree(Params, extra=("robot_id",)) == {"gate_chi2": None, "tick_rate_hz": None,
                                                     "pid": {"kp": None, "ki": None}, "robot_id": None}


def test_declared_keys_pass():
    reject_unknown({"gate_chi2": 4.0, "pid": {"kp": 0.5}}, key_tree(Params))


@pytest.mark.parametrize("d, text", [
    ({"gate_chi": 4.0}, "unknown parameter '~gate_chi' (did you mean '~gate_chi2'?)"),
    ({"tick_rate": 5.0}, "unknown parameter '~tick_rate' (did you mean '~tick_rate_hz'?)"),
    ({"pid": {"k_p": 0.5}}, "unknown parameter '~pid.k_p' (did you mean '~pid.kp'?)"),
])
def test_typo_named_with_suggestion(d, text):
    with pytest.raises(ParamError) as err:
        reject_unknown(d, key_tree(Params))
    assert text in str(err.value)


def test_unrelated_key_has_no_suggestion_and_all_are_listed():
    problems = unknown_keys({"zzz": 1, "gate_chi": 2}, key_tree(Params))
    assert problems == ["unknown parameter '~gate_chi' (did you mean '~gate_chi2'?)",
                        "unknown parameter '~zzz'"]


def test_one_error_class():
    assert issubclass(ParamError, ConfigError)
    with pytest.raises(ConfigError):
        reject_unknown({"x": 1}, {})


def test_frames_default_to_the_robots_prefix_and_are_taken_out_of_the_private_dict():
    private = {"gate_chi2": 16.0}
    frames = config.pop_frames(private, 3)
    assert frames == config.Frames("map", "robot3/odom", "robot3/base_link")
    assert private == {"gate_chi2": 16.0}
    private = {"map_frame": "world", "base_frame": "agv3/base_footprint", "odom_frame": "agv3/odom", "k1": 1.0}
    assert config.pop_frames(private, 3) == config.Frames("world", "agv3/odom", "agv3/base_footprint")
    assert private == {"k1": 1.0}        # the package's own check then sees only its keys


@pytest.mark.parametrize("key, value", [("map_frame", "/map"), ("map_frame", ""), ("odom_frame", 3),
                                        ("base_frame", "robot1/base link")])
def test_a_bad_frame_id_is_refused_naming_the_key(key, value):
    with pytest.raises(config.ConfigError, match="'~%s'" % key):
        config.pop_frames({key: value}, 1)


@dataclass(frozen=True)
class Tuned:
    kp: float = schema.ranged("1/s", 0.0, 5.0, "gain", tunable=True)
    rate_hz: float = schema.ranged("Hz", 1.0, 100.0, "loop rate")
    name: str = "x"


def test_ranged_fields_carry_unit_range_and_tunable_flag():
    assert list(schema.ranges(Tuned)) == ["kp", "rate_hz"]
    assert list(schema.tunables(Tuned)) == ["kp"]
    assert schema.tunables(Tuned)["kp"] == schema.Range("1/s", 0.0, 5.0, "gain", True)
    with pytest.raises(ValueError):
        schema.ranged("m", 2.0, 1.0, "empty")


def test_check_ranges_names_key_range_and_unit():
    schema.check_ranges({"kp": 5.0, "rate_hz": 1.0, "name": "y"}, Tuned)
    with pytest.raises(ParamError, match=r"'~rate_hz' must be within \[1, 100\] Hz, got 0.5"):
        schema.check_ranges({"kp": 1.0, "rate_hz": 0.5}, Tuned)


def test_reconfigure_entries_take_the_yaml_defaults_and_refuse_drift():
    assert schema.reconfigure_entries(Tuned, {"kp": 2, "rate_hz": 10.0}) == [("kp", 2.0, 0.0, 5.0, "gain, 1/s")]
    with pytest.raises(ParamError, match="'~kp' is not in the package YAML"):
        schema.reconfigure_entries(Tuned, {"k_p": 2.0})      # renamed in the YAML only
    with pytest.raises(ParamError, match="outside its range"):
        schema.reconfigure_entries(Tuned, {"kp": 7.0})
    with pytest.raises(ParamError, match="finite number"):
        schema.reconfigure_entries(Tuned, {"kp": "fast"})


@dataclass(frozen=True)
class Noisy:
    q: tuple = schema.ranged("1", 0.0, 1.0, "noise", tunable=True, components=("x", "v"), default=(0.1, 0.2))


def test_a_vector_field_is_one_entry_per_component():
    assert schema.reconfigure_entries(Noisy, {"q": [0.1, 0.2]}) == [("q_x", 0.1, 0.0, 1.0, "noise: x, 1"),
                                                                     ("q_v", 0.2, 0.0, 1.0, "noise: v, 1")]
    assert schema.unfold_entries(Noisy, {"q": [0.1, 0.2]}) == {"q_x": 0.1, "q_v": 0.2}
    assert schema.fold_entries(Noisy, {"q_x": 0.3, "q_v": 0.2, "groups": {}}) == {"q": [0.3, 0.2]}
    with pytest.raises(ParamError, match="list of 2 numbers"):
        schema.reconfigure_entries(Noisy, {"q": [0.1]})
    with pytest.raises(ParamError, match="within"):
        schema.check_ranges({"q": (0.1, 2.0)}, Noisy)


@dataclass(frozen=True)
class Inner:
    kp: float = schema.ranged("rad/rad", 0.0, 1.0, "gain", min_open=True, default=0.8)


@dataclass(frozen=True)
class Declared:
    rate_hz: float = schema.ranged("Hz", 0.0, math.inf, "rate", min_open=True, default=10.0)
    count: int = schema.integer("1", 2, math.inf, "count", default=8)
    std: tuple = schema.ranged("m", 0.0, math.inf, "std", components=("x", "y"), min_open=True, default=(0.1, 0.1))
    on: bool = schema.flag("switch", default=True)
    mode: str = schema.choice(("a", "b"), "mode", default="a")
    port: str = schema.text("device", default="/dev/x")
    senders: tuple = schema.names("publishers", default=())
    pid: Inner = field(default_factory=Inner)


def test_read_keeps_defaults_converts_and_recurses():
    p = schema.read(Declared, {"rate_hz": "20", "count": 3.0, "std": [0.2, 0.3], "mode": "b", "senders": ["hw"],
                               "pid": {"kp": 1}})
    assert (p.rate_hz, p.count, p.std, p.mode, p.senders, p.pid.kp) == (20.0, 3, (0.2, 0.3), "b", ("hw",), 1.0)
    assert isinstance(p.count, int) and p.on is True and p.port == "/dev/x"
    assert schema.read(Declared, None) == Declared()
    assert set(schema.declarations(Declared)) == {"rate_hz", "count", "std", "on", "mode", "port", "senders"}


@pytest.mark.parametrize("d, words", [
    ({"rate_hz": 0}, r"'~rate_hz' must be > 0 Hz, got 0"),
    ({"rate_hz": True}, r"'~rate_hz' must be a number"),
    ({"rate_hz": float("inf")}, r"'~rate_hz' must be a finite number"),
    ({"count": 2.5}, r"'~count' must be an integer"),
    ({"count": 1}, r"'~count' must be >= 2, got 1"),
    ({"std": [0.1]}, r"'~std' must be a list of 2 numbers \(x, y\)"),
    ({"std": [0.1, -1.0]}, r"'~std' element 'y' must be > 0 m"),
    ({"on": 1}, r"'~on' must be true or false"),
    ({"mode": "c"}, r"'~mode' must be one of a\|b"),
    ({"port": ""}, r"'~port' must be a non-empty string"),
    ({"senders": "hw"}, r"'~senders' must be a list of node names"),
    ({"pid": {"kp": 0.0}}, r"'~pid.kp' must be within \(0, 1\] rad/rad, got 0.0"),
    ({"pid": 3}, r"'~pid' must be a mapping"),
    ({"pid": {"k_p": 0.5}}, r"unknown parameter '~pid.k_p' \(did you mean '~pid.kp'\?\)"),
])
def test_read_refuses_by_name(d, words):
    with pytest.raises(ParamError, match=words):
        schema.read(Declared, d)


def test_read_require_all_and_undeclared_fields():
    with pytest.raises(ParamError, match="missing parameter '~count'"):
        schema.read(Declared, {"rate_hz": 1.0}, require_all=True)

    @dataclass(frozen=True)
    class Loose:
        x: float = 1.0
    with pytest.raises(TypeError, match="no declaration"):
        schema.read(Loose, {"x": 2.0})
