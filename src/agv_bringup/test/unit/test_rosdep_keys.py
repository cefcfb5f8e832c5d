"""package.xml declares each third-party Python module with a key rosdep can resolve: the rosdistro's
python3-filterpy-pip, and rosdep/agv_ws.yaml's pip keys for py_trees 2.2.3 and OpenCV 4.10 with
version_gte where the code needs it; the YAML's pins are requirements.txt's. A robot's rosdep pulls no
lab-only dependency: agv_bringup's closure through the workspace's packages (every dependency type
rosdep installs by default) holds no rviz, matplotlib, Xvfb or ImageMagick and not agv_lab, no lower
package depends on agv_bringup or agv_lab, and docs/DEPLOYMENT.md's robot command leaves agv_lab out."""
import os
import re
import shutil
import xml.etree.ElementTree as ET

import yaml
from catkin_pkg.packages import find_packages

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
    root = ET.parse(os.path.join(SRC, "agv_description", "package.xml")).getroot()   # description.launch
    rsp = [e for e in root if e.text == "robot_state_publisher"]
    assert rsp and rsp[0].get("version_gte") == "1.15.2"


# ----------------------------------------------------------------------------- robot-side rosdep

LAB_ONLY = {"rviz", "python3-matplotlib", "xvfb", "imagemagick", "camera_calibration"}
LOWER = ("agv_common", "agv_msgs", "agv_description", "agv_sim", "agv_aruco", "agv_ekf", "agv_apf_control", "agv_bt",
         "rotating_platform_arduino")
#: what ``rosdep install`` installs by default (its --dependency-types default: all of them)
ROSDEP_TYPES = ("build_depends", "buildtool_depends", "build_export_depends", "buildtool_export_depends",
                "exec_depends", "test_depends", "doc_depends")


def _keys(package):
    """Every key of a catkin_pkg Package that rosdep install resolves by default (conditions evaluated)."""
    package.evaluate_conditions({"ROS_VERSION": "1", "ROS_PYTHON_VERSION": "3", "ROS_DISTRO": "noetic"})
    return {d.name for kind in ROSDEP_TYPES for d in getattr(package, kind) if d.evaluated_condition is not False}


def _workspace(root=SRC):
    """name -> keys of each package rosdep --from-paths ROOT finds (catkin_pkg.find_packages, as rosdep does)."""
    return {p.name: _keys(p) for p in find_packages(root).values()}


def _closure(ws, name):
    """(workspace packages, other keys) reached from package ``name`` through workspace packages."""
    packages, keys, todo = set(), set(), [name]
    while todo:
        pkg = todo.pop()
        if pkg in packages:
            continue
        packages.add(pkg)
        for key in ws[pkg]:
            (todo.append(key) if key in ws else keys.add(key))
    return packages, keys


def test_a_robot_needs_no_lab_only_dependency():
    ws = _workspace()
    packages, keys = _closure(ws, "agv_bringup")
    assert "agv_lab" not in packages, packages
    assert not keys & LAB_ONLY, keys & LAB_ONLY
    assert set(LOWER) <= packages        # robot.launch's packages are all reached
    lab_packages, lab_keys = _closure(ws, "agv_lab")       # the check can fail: the lab's closure has them
    assert "agv_bringup" in lab_packages and LAB_ONLY <= lab_keys


def test_no_lower_package_depends_on_bringup_or_lab():
    ws = _workspace()
    for name in LOWER:
        assert not ws[name] & {"agv_bringup", "agv_lab"}, name
        assert not _closure(ws, name)[0] & {"agv_bringup", "agv_lab"}, name


def _deployment_robot_block():
    text = open(os.path.join(WS, "docs", "DEPLOYMENT.md")).read()
    start = text.index("On each robot (without the lab PC's package agv_lab")
    return re.search(r"```bash\n(.*?)```", text[start:], re.S).group(1).splitlines()


def test_the_documented_robot_install_leaves_the_lab_out(tmp_path):
    """DEPLOYMENT.md's robot commands on a copy of the workspace's package.xml files: the packages that
    ``rosdep install --from-paths src`` then finds are agv_bringup's closure, without agv_lab."""
    lines = _deployment_robot_block()
    assert "rosdep install --from-paths src --ignore-src -r -y" in lines
    ignores = [line.split()[1] for line in lines if line.startswith("touch ") and line.endswith("CATKIN_IGNORE")]
    assert ignores == ["src/agv_lab/CATKIN_IGNORE"]
    for name in os.listdir(SRC):
        if os.path.isfile(os.path.join(SRC, name, "package.xml")):
            os.makedirs(str(tmp_path / "src" / name))
            shutil.copy(os.path.join(SRC, name, "package.xml"), str(tmp_path / "src" / name))
    for path in ignores:
        (tmp_path / path).write_text("")
    robot = _workspace(str(tmp_path / "src"))
    assert "agv_lab" not in robot
    assert set(robot) == _closure(_workspace(), "agv_bringup")[0]
    assert not set().union(*robot.values()) & LAB_ONLY
