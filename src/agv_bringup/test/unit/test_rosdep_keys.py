"""package.xml declares each third-party Python module with a key rosdep can resolve: the rosdistro's
python3-filterpy-pip, and rosdep/agv_ws.yaml's pip keys for py_trees 2.2.3 and OpenCV 4.10 with
version_gte where the code needs it; the YAML's pins are requirements.txt's."""
import os
import re
import xml.etree.ElementTree as ET

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
WS = os.path.normpath(os.path.join(HERE, "..", "..", "..", ".."))
SRC = os.path.join(WS, "src")
NEEDS = {"py_trees": ("agv_ws_py_trees_pip", "2.2.3"), "cv2": ("agv_ws_opencv_pip", "4.7"),
         "filterpy": ("python3-filterpy-pip", None)}


def _imports(pkg):
    found = set()
    for root, _, files in os.walk(os.path.join(SRC, pkg)):
        if "/test" in root[len(SRC):]:
            continue
        for name in files:
            path = os.path.join(root, name)
            if name.endswith(".py") or os.path.dirname(path).endswith(("/nodes", "/scripts")):
                try:
                    text = open(path).read()
                except UnicodeDecodeError:
                    continue
                found |= {m for m in NEEDS if re.search(r"^\s*(import|from) %s\b" % m, text, re.M)}
    return found


def test_every_module_has_its_key_with_the_version_the_code_needs():
    for pkg in sorted(os.listdir(SRC)):
        xml = os.path.join(SRC, pkg, "package.xml")
        if not os.path.isfile(xml):
            continue
        deps = {e.text: e.get("version_gte") for e in ET.parse(xml).getroot() if e.tag.endswith("depend")}
        for module in _imports(pkg):
            key, version = NEEDS[module]
            assert key in deps, "%s imports %s but its package.xml lacks %s" % (pkg, module, key)
            assert deps[key] == version, (pkg, key, deps[key])
        assert "python3-opencv" not in deps, pkg        # focal's 4.2: no ArucoDetector


def test_workspace_rosdep_yaml_pins_the_constraints():
    keys = yaml.safe_load(open(os.path.join(WS, "rosdep", "agv_ws.yaml")))
    pins = dict(line.strip().split("==") for line in open(os.path.join(WS, "requirements.txt"))
                if "==" in line and not line.startswith("#"))
    for key, pip_name in (("agv_ws_py_trees_pip", "py-trees"), ("agv_ws_opencv_pip", "opencv-python-headless")):
        for distro in ("ubuntu", "debian"):
            assert keys[key][distro]["pip"]["packages"] == ["%s==%s" % (pip_name, pins[pip_name])]


def test_robot_state_publisher_new_enough_for_tf_prefix():
    root = ET.parse(os.path.join(SRC, "agv_bringup", "package.xml")).getroot()
    rsp = [e for e in root if e.text == "robot_state_publisher"]
    assert rsp and rsp[0].get("version_gte") == "1.15.2"
