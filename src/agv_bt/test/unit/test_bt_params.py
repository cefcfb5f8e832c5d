"""bt.yaml and its validated dataclass: the defaults are the file's values, bad values fail by name."""
import dataclasses

import pytest

from agv_bt.params import BtParams, PidGains, default_params_path, load_params
from agv_common.config import ConfigError, load_yaml
from agv_common.schema import ParamError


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
    with pytest.raises(ParamError) as err:
        BtParams.from_dict(d)
    assert text in str(err.value)


def test_tunable_fields_and_the_generated_configs():
    from agv_common import schema
    d = load_yaml(default_params_path())
    assert list(schema.tunables(BtParams)) == ["landmarks_duration_s", "straight_duration_s", "track_duration_s"]
    assert list(schema.tunables(PidGains)) == ["kp", "ki", "kd"]
    for module, cls, yaml_part in (("agv_bt.cfg.BtConfig", BtParams, d),
                                   ("agv_bt.cfg.BtPidConfig", PidGains, d["pid"])):
        cfg = pytest.importorskip(module)
        entries = schema.reconfigure_entries(cls, yaml_part)      # what cfg/Bt.cfg, cfg/BtPid.cfg add
        assert cfg.defaults == {e[0]: e[1] for e in entries}
        assert (cfg.min, cfg.max) == ({e[0]: e[2] for e in entries}, {e[0]: e[3] for e in entries})


def test_retune_top_level_and_pid():
    from agv_bt.params import retune
    d = load_yaml(default_params_path())
    p, source, changed = retune(BtParams(), d, {"straight_duration_s": 3.0, "track_duration_s": 5.0})
    assert (p.straight_duration_s, source["straight_duration_s"]) == (3.0, 3.0)
    assert changed == {"straight_duration_s": (5.0, 3.0)}
    p, source, changed = retune(p, source, {"kp": 0.5}, "pid")
    assert (p.pid.kp, p.pid.ki, source["pid"]["kp"], changed) == (0.5, 1.0, 0.5, {"kp": (0.8, 0.5)})
    assert d["pid"]["kp"] == 0.8 and p.straight_duration_s == 3.0


@pytest.mark.parametrize("changes, section, words", [
    ({"kp": 0.0}, "pid", "~pid.kp"), ({"ki": 20.0}, "pid", r"\[0, 10\]"),
    ({"landmarks_duration_s": 1.0}, None, "landmarks_min_duration_s"),     # below the risk policy's minimum
    ({"tick_rate_hz": 5.0}, None, "'~tick_rate_hz' is not live-tunable"), ({"kp": 0.5}, None, "'~kp' is not")])
def test_retune_refuses_invalid_changes(changes, section, words):
    from agv_bt.params import retune
    with pytest.raises(ConfigError, match=words):
        retune(BtParams(), load_yaml(default_params_path()), changes, section)
