"""Bridge parameter validation (config/platform.yaml)."""
import os

import pytest
import yaml

from rotating_platform_arduino.params import BridgeParams, ParamError, split_bridge_arg

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "platform.yaml")


def test_yaml_matches_dataclass_defaults():
    with open(CONFIG) as f:
        d = yaml.safe_load(f)
    p = BridgeParams.from_dict(d)
    assert set(d) == set(BridgeParams.__dataclass_fields__)
    assert p == BridgeParams()
    assert p.baud == 115200 and p.sync_timeout_s == 15.0


def test_int_accepted_for_float_and_overrides_kept():
    p = BridgeParams.from_dict({"port": "/tmp/x", "sync_timeout_s": 4, "baud": 57600})
    assert p.port == "/tmp/x" and p.sync_timeout_s == 4.0 and p.baud == 57600


@pytest.mark.parametrize("bad", [{"baud": "fast"}, {"baud": 0}, {"port": ""}, {"sync_timeout_s": 2.0},
                                 {"read_timeout_s": -1.0}, {"publisher_queue_size": True},
                                 {"open_wait_s": float("nan")}])
def test_bad_values_fail_clearly(bad):
    with pytest.raises(ParamError):
        BridgeParams.from_dict(bad)


def test_split_bridge_arg_keeps_ros_arguments():
    argv = ["serial_node", "--bridge", "auto", "__name:=serial_node", "_port:=/tmp/x"]
    assert split_bridge_arg(argv) == ("auto", ["serial_node", "__name:=serial_node", "_port:=/tmp/x"])
    assert split_bridge_arg(["n", "--bridge=rosserial_python", "a:=b"]) == ("rosserial_python", ["n", "a:=b"])
    assert split_bridge_arg(["n", "__log:=/x"]) == ("ours", ["n", "__log:=/x"])


def test_typo_refused_with_suggestion():
    with pytest.raises(ParamError, match=r"unknown parameter '~baudrate' \(did you mean '~baud'\?\)"):
        BridgeParams.from_dict({"baudrate": 57600})
