"""bt.yaml and its validated dataclass: the defaults are the file's values, bad values fail by name."""
import dataclasses

import pytest

from agv_bt.params import BtParams, PidGains, default_params_path, load_params
from agv_common.config import ConfigError, load_yaml


def test_yaml_has_every_key_and_equals_the_defaults():
    d = load_yaml(default_params_path())
    top = {f.name for f in dataclasses.fields(BtParams)}
    assert set(d) == top
    assert set(d["pid"]) == {f.name for f in dataclasses.fields(PidGains)}
    assert load_params() == BtParams()                  # one value each: no default differs from the file


def test_values_read():
    p = BtParams.from_dict({"tick_rate_hz": 20, "track_duration_s": "3.5", "pid": {"kp": 0.5, "ki": 0}})
    assert p.tick_rate_hz == 20.0 and p.tick_period_s == pytest.approx(0.05)
    assert p.track_duration_s == 3.5 and p.pid.kp == 0.5 and p.pid.ki == 0.0
    assert p.straight_duration_s == 5.0                 # missing: default


@pytest.mark.parametrize("d, key", [
    ({"tick_rate_hz": 0}, "~tick_rate_hz"),
    ({"robot_lost_timeout_s": -1}, "~robot_lost_timeout_s"),
    ({"landmarks_duration_s": "five"}, "~landmarks_duration_s"),
    ({"straight_duration_s": float("nan")}, "~straight_duration_s"),
    ({"servo_margin_rad": -0.1}, "~servo_margin_rad"),
    ({"landmark_max_view_angle_rad": 1.6}, "~landmark_max_view_angle_rad"),
    ({"pid": {"kp": 1.5}}, "~pid.kp"),
    ({"pid": {"kd": -0.1}}, "~pid.kd"),
    ({"pid": {"integral_band_rad": 0}}, "~pid.integral_band_rad"),
])
def test_bad_values_fail_naming_the_key(d, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        BtParams.from_dict(d)


@pytest.mark.parametrize("d, text", [
    ({"tick_rate": 5.0}, "'~tick_rate' (did you mean '~tick_rate_hz'?)"),
    ({"pid": {"k_p": 0.5}}, "'~pid.k_p' (did you mean '~pid.kp'?)"),
])
def test_typo_refused_with_suggestion(d, text):
    with pytest.raises(ConfigError) as err:
        BtParams.from_dict(d)
    assert text in str(err.value)
