"""The lab nodes' parameters (config/experiment.yaml, config/markers.yaml) are their schema: the files
give the declared defaults, a typo is refused with the nearest declared name, a bad value by name."""
import os

import pytest

from agv_common import config
from agv_common.schema import ParamError
from agv_lab.progress import ExperimentParams
from agv_lab.viz import MarkerParams

CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config")
NODES = [(ExperimentParams, "experiment.yaml"), (MarkerParams, "markers.yaml")]


def _yaml(name):
    return config.load_yaml(os.path.join(CONFIG, name))


@pytest.mark.parametrize("cls, name", NODES)
def test_each_yaml_gives_the_schema_defaults(cls, name):
    assert cls.from_dict(_yaml(name)) == cls()


@pytest.mark.parametrize("cls, name, key, typo", [
    (ExperimentParams, "experiment.yaml", "clock_timeout_s", "clock_timeout"),
    (MarkerParams, "markers.yaml", "rate_hz", "rate")])
def test_a_typo_is_refused_with_the_suggestion(cls, name, key, typo):
    d = _yaml(name)
    d[typo] = d.pop(key)
    with pytest.raises(ParamError, match=r"unknown parameter '~%s' \(did you mean '~%s'\?\)" % (typo, key)):
        cls.from_dict(d)


@pytest.mark.parametrize("cls, name, key, value", [(ExperimentParams, "experiment.yaml", "progress_period_s", 0),
                                                   (ExperimentParams, "experiment.yaml", "shutdown_at_end", "yes"),
                                                   (MarkerParams, "markers.yaml", "circle_segments", 2),
                                                   (MarkerParams, "markers.yaml", "frame_id", "")])
def test_bad_values_are_refused_naming_the_key(cls, name, key, value):
    d = _yaml(name)
    d[key] = value
    with pytest.raises(ParamError, match="'~%s'" % key):
        cls.from_dict(d)
