"""control.yaml defaults, robot-derived limits and clear failures."""
import pytest

from agv_apf_control.params import ParamError, params_from_dict


def test_yaml_defaults(params, hardware):
    assert (params.k1, params.k2, params.k3) == (0.25, 50.0, 0.5)
    assert params.max_position_error_m < params.max_slope_per_m
    assert (params.r_m, params.R_m) == (0.45, 1.0)
    assert params.perception == "paper"
    assert params.max_v_m_s == hardware.drive.max_v_m_s == 0.25
    assert params.max_omega_rad_s == hardware.drive.max_omega_rad_s == 1.5
    assert params.max_wheel_speed_m_s == hardware.drive.max_wheel_speed_m_s == 0.40
    assert params.wheel_separation_m == hardware.drive.wheel_separation_m
    # a stale robot grows at the robots' own top speed (robot.yaml), after about one report period
    assert params.stale_growth_m_s == hardware.drive.max_v_m_s == 0.25
    assert (params.stale_grace_s, params.stale_growth_max_m) == (0.5, 1.0)


def test_stale_growth_zero_is_allowed(control_dict, hardware):
    p = params_from_dict(dict(control_dict, stale_growth_m_s=0.0, stale_grace_s=0.0, stale_growth_max_m=0.0), hardware)
    assert (p.stale_growth_m_s, p.stale_grace_s, p.stale_growth_max_m) == (0.0, 0.0, 0.0)


def test_explicit_limits_override_robot(control_dict, hardware):
    p = params_from_dict(dict(control_dict, max_v_m_s=0.1, max_omega_rad_s=0.8), hardware)
    assert (p.max_v_m_s, p.max_omega_rad_s) == (0.1, 0.8)


@pytest.mark.parametrize("key, value, words", [
    ("k2", None, "~k2"), ("k1", -1.0, "~k1"), ("rate_hz", "fast", "~rate_hz"), ("apf_gain", float("nan"), "~apf_gain"),
    ("R_m", 0.4, "~R_m"), ("max_position_error_m", 1.0, "~max_position_error_m"),
    ("perception", "radio", "paper|network|both"), ("max_v_m_s", 0.0, "~max_v_m_s"),
    ("stale_growth_m_s", None, "~stale_growth_m_s"), ("stale_growth_m_s", -0.1, ">= 0"),
    ("stale_grace_s", float("inf"), "~stale_grace_s"), ("stale_growth_max_m", "far", "~stale_growth_max_m")])
def test_bad_values_fail_clearly(control_dict, hardware, key, value, words):
    d = dict(control_dict)
    if value is None:
        del d[key]
    else:
        d[key] = value
    with pytest.raises(ParamError, match=words.replace("|", r"\|")):
        params_from_dict(d, hardware)


def test_typo_refused_with_suggestion(control_dict, hardware):
    d = dict(control_dict)
    d["apf_gian"] = d.pop("apf_gain")
    with pytest.raises(ParamError, match=r"unknown parameter '~apf_gian' \(did you mean '~apf_gain'\?\)"):
        params_from_dict(d, hardware)


def test_tunable_fields_and_their_ranges_hold_the_yaml(control_dict):
    from agv_common import schema
    from agv_apf_control.params import ControlParams
    assert list(schema.tunables(ControlParams)) == ["k1", "k2", "k3", "r_m", "R_m", "apf_gain", "max_slope_per_m",
                                                    "max_position_error_m"]
    entries = schema.reconfigure_entries(ControlParams, control_dict)     # what cfg/Control.cfg adds
    assert [(e[0], e[1]) for e in entries] == [(k, float(control_dict[k])) for k in schema.tunables(ControlParams)]
    renamed = dict(control_dict)
    renamed["k_1"] = renamed.pop("k1")
    with pytest.raises(ParamError, match="'~k1' is not in the package YAML"):
        schema.reconfigure_entries(ControlParams, renamed, error=ParamError)


def test_generated_config_matches_the_schema(control_dict):
    """The built cfg module (devel space) is the schema's: a stale build or a hand-edited .cfg fails."""
    cfg = pytest.importorskip("agv_apf_control.cfg.ControlConfig")
    from agv_common import schema
    from agv_apf_control.params import ControlParams
    entries = schema.reconfigure_entries(ControlParams, control_dict)
    assert cfg.defaults == {e[0]: e[1] for e in entries}
    assert (cfg.min, cfg.max) == ({e[0]: e[2] for e in entries}, {e[0]: e[3] for e in entries})


def test_out_of_range_start_value_is_refused(control_dict, hardware):
    with pytest.raises(ParamError, match=r"'~k1' must be within \(0, 5\] 1/s"):
        params_from_dict(dict(control_dict, k1=6.0), hardware)


def test_retune_swaps_valid_values_and_reports_the_change(control_dict, hardware):
    from agv_apf_control.params import retune
    p, source, changed = retune(control_dict, {"k1": 0.5, "k2": 50.0}, hardware)
    assert (p.k1, p.k2, source["k1"]) == (0.5, 50.0, 0.5)
    assert changed == {"k1": (0.25, 0.5)}
    assert control_dict["k1"] == 0.25            # the caller's dict is not touched


@pytest.mark.parametrize("changes, words", [
    ({"R_m": 0.4}, "must exceed '~r_m'"), ({"k1": 0.0}, "~k1"), ({"max_position_error_m": 1.5}, "below"),
    ({"rate_hz": 5.0}, "'~rate_hz' is not live-tunable"), ({"k3": 11.0}, r"within \(0, 10\]")])
def test_retune_refuses_invalid_changes(control_dict, hardware, changes, words):
    from agv_apf_control.params import retune
    with pytest.raises(ParamError, match=words):
        retune(control_dict, changes, hardware)
