"""config/aruco.yaml loads, and bad values fail with a message naming the key."""
import copy

import pytest
import yaml

from agv_aruco.params import ParamError, default_params_path, load_params, params_from_dict


@pytest.fixture()
def raw():
    with open(default_params_path()) as stream:
        return yaml.safe_load(stream)


def test_defaults_load():
    p = load_params()
    assert p.method == "paper" and p.dictionary == "DICT_5X5_1000"
    assert 0.0 < p.ambiguity_ratio <= 1.0 and p.covariance.landmark.position_floor_m > 0.0


@pytest.mark.parametrize("path,value,text", [
    (("method",), "magic", "method"),
    (("ambiguity_ratio",), 1.5, "ambiguity_ratio"),
    (("max_reprojection_error_px",), -1.0, "max_reprojection_error_px"),
    (("covariance", "device_paper", "position_floor_m"), 0.0, "covariance.device_paper.position_floor_m"),
    (("timing", "angle_max_gap_s"), "soon", "timing.angle_max_gap_s"),
    (("timing", "angle_latency_s"), -0.01, "timing.angle_latency_s"),
    (("timing", "angle_rate_window_s"), 0.0, "timing.angle_rate_window_s"),
    (("landmark", "planar_refine"), "yes", "landmark.planar_refine"),
    (("detector", "edge_refine_side_fraction"), [0.8, 0.2], "detector.edge_refine_side_fraction"),
    (("detector", "edge_refine_side_fraction"), 0.5, "detector.edge_refine_side_fraction"),
    (("planar_fit_tolerance",), 0.0, "planar_fit_tolerance"),
    (("sqpnp_above_rms_px",), -0.1, "sqpnp_above_rms_px"),
    (("detector", "edge_refine_profile_modules"), [0.1, 0.5], "detector.edge_refine_profile_modules"),
    (("detector", "edge_refine_profile_modules"), [-0.5, 0.5, 1.0], "detector.edge_refine_profile_modules"),
    (("detector", "edge_refine_profile_samples"), 2, "detector.edge_refine_profile_samples"),
    (("planar_fit_iterations",), 2.5, "planar_fit_iterations"),
    (("covariance", "device_rigid", "inflation"), 0.9, "covariance.device_rigid.inflation"),
    (("dictionary",), "", "dictionary"),
])
def test_bad_values_name_the_key(raw, path, value, text):
    d = copy.deepcopy(raw)
    node = d
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ParamError, match=text.replace(".", r"\.")):
        params_from_dict(d)


def test_missing_key(raw):
    del raw["timing"]["odom_max_age_s"]
    with pytest.raises(ParamError, match="timing.odom_max_age_s"):
        params_from_dict(raw)


def test_optional_keys_keep_their_defaults(raw):
    """opencv_threads, joint_states_publishers and a sigma model's information keys may be left out."""
    del raw["opencv_threads"], raw["joint_states_publishers"]
    del raw["covariance"]["device_rigid"]["information_gain"], raw["covariance"]["device_rigid"]["information_floor_px"]
    p = params_from_dict(raw)
    assert (p.opencv_threads, p.joint_states_publishers) == (1, ())
    assert (p.covariance.device_rigid.information_gain, p.covariance.device_rigid.information_floor_px) == (0.0, 0.0)
    assert p.detector.edge_refine_profile == (-0.5, 0.5, 9)     # the two YAML keys as refine's one argument


def test_typo_refused_with_suggestion(raw):
    bad = copy.deepcopy(raw)
    bad["methd"] = bad.pop("method")
    with pytest.raises(ParamError, match=r"unknown parameter '~methd' \(did you mean '~method'\?\)"):
        params_from_dict(bad)
    bad = copy.deepcopy(raw)
    bad["detector"]["edge_refine_profile_module"] = bad["detector"].pop("edge_refine_profile_modules")
    with pytest.raises(ParamError, match=r"'~detector.edge_refine_profile_module' \(did you mean "
                                         r"'~detector.edge_refine_profile_modules'\?\)"):
        params_from_dict(bad)
    bad = copy.deepcopy(raw)
    bad["covariance"]["landmark"]["inflaton"] = 2.0
    with pytest.raises(ParamError, match=r"'~covariance.landmark.inflaton' \(did you mean "
                                         r"'~covariance.landmark.inflation'\?\)"):
        params_from_dict(bad)


def test_joint_states_publishers(raw):
    assert params_from_dict(raw).joint_states_publishers == ()          # aruco.yaml: [] = any publisher
    d = copy.deepcopy(raw)
    d["joint_states_publishers"] = ["hardware"]
    assert params_from_dict(d).joint_states_publishers == ("hardware",)
    d["joint_states_publishers"] = "hardware"
    with pytest.raises(ParamError, match="joint_states_publishers"):
        params_from_dict(d)


def test_a_platform_angles_time_sigma_depends_on_whether_it_was_stamped(raw):
    """Samples stamped on arrival carry the fallback latency; stamped ones rosserial's sync residual."""
    d = copy.deepcopy(raw)
    d["timing"]["angle_latency_s"], d["timing"]["angle_stamp_sigma_s"] = 0.03, 0.01
    timing = params_from_dict(d).timing
    assert (timing.angle_time_sigma_s(unstamped=True), timing.angle_time_sigma_s(unstamped=False)) == (0.03, 0.01)
    d["timing"]["angle_stamp_sigma_s"] = -0.01
    with pytest.raises(ParamError, match="timing.angle_stamp_sigma_s"):
        params_from_dict(d)
