"""agv_common.schema: undeclared keys are refused with the nearest declared name."""
from dataclasses import dataclass, field

import pytest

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
