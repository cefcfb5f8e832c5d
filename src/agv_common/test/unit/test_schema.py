"""agv_common.schema: undeclared keys are refused with the nearest declared name."""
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
