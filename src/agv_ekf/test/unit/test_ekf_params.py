"""config/ekf.yaml loads, and every kind of bad value fails with the key's name."""
import pytest

from agv_common.config import load_yaml
from agv_ekf.params import ParamsError, default_params_path, ekf_params_from_dict, load_default_params


def defaults():
    return load_yaml(default_params_path())


def test_the_schema_defaults_are_the_yaml_values():
    from agv_ekf.params import EkfParams
    assert load_default_params() == EkfParams()


def test_defaults_load():
    p = load_default_params()
    assert p.init_from == "scenario"
    assert p.landmark_covariance == "message"
    assert len(p.process_noise_density) == 5 and len(p.encoder_std) == 2 and len(p.landmark_std) == 3
    assert p.gate_chi2 == pytest.approx(16.266)
    assert p.history_s == pytest.approx(1.0)


@pytest.mark.parametrize("key", sorted(load_yaml(default_params_path())))
def test_missing_key_named(key):
    d = defaults()
    del d[key]
    with pytest.raises(ParamsError, match="'~%s'" % key):
        ekf_params_from_dict(d)


@pytest.mark.parametrize("key, value", [
    ("init_from", "gps"),
    ("initial_std", [0.1, 0.1]),
    ("initial_std", [0.1, 0.1, 0.1, 0.1, -0.1]),
    ("process_noise_density", [0.0, 1, 1, 1, 1]),
    ("encoder_std", "0.1"),
    ("landmark_covariance", "both"),
    ("landmark_std", [0.1, float("nan"), 0.1]),
    ("gate_chi2", 0),
    ("history_s", "long"),
    ("recovery_min_fixes", 1),
    ("recovery_min_fixes", 4.5),
    ("recovery_window_s", 0.0),
    ("recovery_min_span_s", -0.1),
    ("recovery_min_span_s", 3.0),      # not shorter than recovery_window_s
    ("recovery_consensus_chi2", float("nan")),
    ("tick_jump_slack_ticks", 2.5),
    ("tick_jump_slack_ticks", -1),
    ("log_throttle_s", float("inf")),
])
def test_bad_values_named(key, value):
    d = defaults()
    d[key] = value
    with pytest.raises(ParamsError, match="'~%s'" % key):
        ekf_params_from_dict(d)


def test_the_error_is_agv_commons_one_class():
    from agv_common.schema import ParamError
    assert ParamsError is ParamError


def test_typo_refused_with_suggestion():
    d = dict(load_yaml(default_params_path()))
    d["gate_chi"] = d.pop("gate_chi2")
    with pytest.raises(ParamsError, match=r"unknown parameter '~gate_chi' \(did you mean '~gate_chi2'\?\)"):
        ekf_params_from_dict(d)


def test_tunable_fields_and_the_generated_config():
    from agv_common import schema
    from agv_ekf.params import EkfParams
    assert list(schema.tunables(EkfParams)) == ["process_noise_density", "landmark_covariance_scale", "gate_chi2"]
    entries = schema.reconfigure_entries(EkfParams, defaults())      # what cfg/Ekf.cfg adds
    cfg = pytest.importorskip("agv_ekf.cfg.EkfConfig")
    noise = dict(zip(("x", "y", "theta", "v", "omega"), defaults()["process_noise_density"]))
    assert cfg.defaults == {e[0]: e[1] for e in entries} == dict(
        {"process_noise_density_" + k: v for k, v in noise.items()}, landmark_covariance_scale=1.0, gate_chi2=16.266)
    assert (cfg.min, cfg.max) == ({e[0]: e[2] for e in entries}, {e[0]: e[3] for e in entries})


def test_process_noise_is_one_entry_per_element_and_one_list_again():
    from agv_common import schema
    from agv_ekf.params import EkfParams, retune
    entries = schema.unfold_entries(EkfParams, defaults())
    entries["process_noise_density_v"] = 0.1
    folded = schema.fold_entries(EkfParams, entries)
    assert folded["process_noise_density"] == [1.0e-5, 1.0e-5, 4.0e-5, 0.1, 0.5]
    params, source, changed = retune(defaults(), folded)
    assert params.process_noise_density == (1.0e-5, 1.0e-5, 4.0e-5, 0.1, 0.5)
    assert list(changed) == ["process_noise_density"]


@pytest.mark.parametrize("changes, words", [({"gate_chi2": 0.0}, "~gate_chi2"),
                                            ({"gate_chi2": 2000.0}, r"within \(0, 1000\], got 2000"),
                                            ({"process_noise_density": [0.0, 1e-5, 4e-5, 0.05, 0.5]},
                                             "~process_noise_density"),
                                            ({"history_s": 2.0}, "'~history_s' is not live-tunable")])
def test_retune_refuses_invalid_changes(changes, words):
    from agv_ekf.params import retune
    with pytest.raises(ParamsError, match=words):
        retune(defaults(), changes)
