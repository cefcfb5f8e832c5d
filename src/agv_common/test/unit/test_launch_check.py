"""agv_common.launch_check: roslaunch's offline resolution of a launch file, its failure, and a stand-in package
found only through the given package path (no master)."""
import os

import pytest

from agv_common import launch_check


def test_a_fake_package_is_found_through_the_package_path_only(tmp_path):
    launch = '<launch><arg name="rate"/><node pkg="rospy" type="x" name="n_$(arg rate)"/></launch>'
    entry = launch_check.fake_package(tmp_path / "pkgs", "fake_driver", {"launch/drv.launch": launch})
    assert os.path.isfile(os.path.join(entry, "fake_driver", "package.xml"))
    top = tmp_path / "top.launch"
    top.write_text('<launch><include file="$(find fake_driver)/launch/drv.launch"><arg name="rate" value="7"/>'
                   '</include></launch>')
    assert launch_check.output("--nodes", top, package_path=entry).split() == ["/n_7"]
    missing = launch_check.run("--nodes", top)                       # not on ROS_PACKAGE_PATH without the entry
    assert missing.returncode != 0 and "fake_driver" in missing.stdout


def test_a_failing_launch_file_raises_with_roslaunchs_output(tmp_path):
    bad = tmp_path / "bad.launch"
    bad.write_text('<launch><arg name="needed"/><node pkg="rospy" type="x" name="n_$(arg needed)"/></launch>')
    with pytest.raises(launch_check.LaunchError, match="needed"):
        launch_check.output("--nodes", bad)
    assert launch_check.output("--nodes", bad, "needed:=a").split() == ["/n_a"]
