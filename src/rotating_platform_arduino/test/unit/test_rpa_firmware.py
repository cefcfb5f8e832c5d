"""Firmware build facts and a ROS-free hardware-in-the-loop run of the real ELF in simavr.

The host side here is the package's own protocol module talking to the firmware over the
harness's pty: handshake with md5sums, parameter request, goal -> AX-12A emulator -> feedback.
"""
import hashlib
import os
import shutil
import struct
import subprocess
import time

import pytest
import serial
from sensor_msgs.msg import JointState

from rotating_platform_arduino import rosserial_protocol as rp

PKG = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FW = os.path.join(PKG, "firmware")
ELF = os.path.join(FW, "build", "platform_firmware.elf")
HARNESS = os.path.join(FW, "build", "simavr_harness")
MEGA_RAM_BYTES = 8192
FLOAT32_MD5 = "73fcbf46b49191e672908e50842a83d4"   # std_msgs/Float32 (genpy)
JOINT_STATE_MD5 = JointState._md5sum                # sensor_msgs/JointState


@pytest.fixture(scope="module")
def built():
    subprocess.run(["make", "-s", "-C", FW], check=True, stdout=subprocess.PIPE)
    assert os.path.exists(ELF) and os.path.exists(HARNESS)
    return ELF


def section_sizes(elf):
    out = subprocess.run(["avr-size", "-A", elf], check=True, stdout=subprocess.PIPE, universal_newlines=True)
    sizes = {}
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def test_ram_use_below_75_percent_of_the_mega(built):
    s = section_sizes(built)
    ram = s[".data"] + s.get(".bss", 0)
    assert 500 < ram < 0.75 * MEGA_RAM_BYTES, "static RAM %d B" % ram


def test_flash_fits_and_contains_the_topic_names(built):
    s = section_sizes(built)
    assert 4000 < s[".text"] + s[".data"] < 253952
    with open(built, "rb") as f:
        blob = f.read()
    for text in (b"platform/joint_states", b"platform/goal_angle", b"std_msgs/Float32", FLOAT32_MD5.encode(),
                 b"sensor_msgs/JointState", JOINT_STATE_MD5.encode(), b"platform_joint"):
        assert text in blob


class Host:
    """Minimal rosserial host on the harness pty (what serial_node does, without ROS)."""

    def __init__(self, port):
        self.ser = serial.Serial(port, 115200, timeout=0.02)
        self.parser = rp.FrameParser()
        self.topics, self.params_asked, self.logs = {}, [], []
        self.joints = []     # (host wall time of arrival, sensor_msgs/JointState)
        self.clock_offset_s = 1000.0    # the host's clock, as sent in time replies: wall time + this
        self.reply_delays = []          # per time reply: its send time - the previous read's return (s)

    @property
    def angles(self):
        return [js.position[0] for _, js in self.joints]

    def pump(self, seconds, param_value=2.0):
        end = time.time() + seconds
        last_return = time.time()
        while time.time() < end:
            data = self.ser.read(max(1, self.ser.in_waiting))
            previous_return, last_return = last_return, time.time()
            for tid, payload in self.parser.feed(data, time.time()):
                if tid in (rp.ID_PUBLISHER, rp.ID_SUBSCRIBER):
                    info = rp.TopicInfo.decode(payload)
                    self.topics[info.topic_name] = (tid, info)
                elif tid == rp.ID_TIME:
                    host_now = time.time() + self.clock_offset_s
                    self.ser.write(rp.frame(rp.ID_TIME, rp.encode_time(int(host_now), int(host_now % 1.0 * 1e9))))
                    # the request reached the pty after the previous read took its bytes: at most this late
                    self.reply_delays.append(host_now - self.clock_offset_s - previous_return)
                elif tid == rp.ID_PARAMETER_REQUEST:
                    self.params_asked.append(rp.decode_param_request(payload))
                    self.ser.write(rp.frame(rp.ID_PARAMETER_REQUEST, rp.encode_param_response(param_value)))
                elif tid == rp.ID_LOG:
                    self.logs.append(rp.decode_log(payload))
                elif tid >= 100:
                    js = JointState()
                    js.deserialize(payload)
                    self.joints.append((time.time(), js))


def check_joint_stamps(host):
    """Each JointState is stamped with nh.now(): the host's clock from rosserial's time sync (wall time +
    clock_offset_s here, 1000 s off wall time, so a stamp from anything but the time sync fails), taken
    when the servo answered: the median arrival - stamp within -250..50 ms; consecutive stamps 20 ms
    apart (PUBLISH_PERIOD_MS). Stamps may follow their arrival: ros_lib adds the whole request-reply delay
    to the host's time, so the device's clock runs ahead of the host's by the time request's way up, which
    on a loaded machine includes the harness's pty thread and this host's read, until the next sync
    (medians of -3 ms at load 25 and -29 ms at load 35 seen; ``reply_delays`` keeps the host's share)."""
    assert all(list(js.name) == ["platform_joint"] and len(js.position) == 1 for _, js in host.joints)
    synced = host.joints[len(host.joints) // 4:]          # well after the first time reply
    lags = sorted(arrival + host.clock_offset_s - js.header.stamp.to_sec() for arrival, js in synced)
    median = lags[len(lags) // 2]
    assert -0.25 < median < 0.05, (median, lags[0], lags[-1], max(host.reply_delays))
    steps = [b.header.stamp.to_sec() - a.header.stamp.to_sec() for (_, a), (_, b) in zip(synced, synced[1:])]
    assert sorted(steps)[len(steps) // 2] == pytest.approx(0.020, abs=0.003) and min(steps) > 0.0


def read_status(path):
    with open(path) as f:
        return dict(line.strip().split("=", 1) for line in f if "=" in line)


def test_firmware_in_simavr_handshake_and_goal(built, tmp_path):
    status = str(tmp_path / "status")
    proc = subprocess.Popen([HARNESS, "--elf", built, "--status", status, "--seconds", "30"],
                            stdout=subprocess.PIPE, universal_newlines=True)
    try:
        line = ""
        while not line.startswith("uart0:"):
            line = proc.stdout.readline()
            assert line, "harness exited"
        host = Host(line.split()[1])
        host.ser.write(rp.TOPIC_REQUEST)
        host.pump(1.0)
        pub_id, pub = host.topics["platform/joint_states"]
        sub_id, sub = host.topics["platform/goal_angle"]
        assert (pub_id, sub_id) == (rp.ID_PUBLISHER, rp.ID_SUBSCRIBER)
        assert pub.md5sum == JOINT_STATE_MD5 and pub.message_type == "sensor_msgs/JointState"
        assert sub.md5sum == FLOAT32_MD5 and sub.message_type == "std_msgs/Float32"
        assert (pub.topic_id, sub.topic_id) == (125, 100)          # ros_lib numbering, 25 subscribers
        assert host.params_asked == ["robot/servo/max_speed_rad_s"]
        assert abs(host.angles[-1]) < 1e-6                           # emulator starts at raw 512
        n0, sim0 = len(host.angles), float(read_status(status)["sim_time_s"])
        host.pump(2.0)
        n1, sim1 = len(host.angles), float(read_status(status)["sim_time_s"])
        # 50 Hz in simulated time (the status file is up to 0.1 s of wall time old at each end)
        assert abs((n1 - n0) - 50.0 * (sim1 - sim0)) <= 8, (n1 - n0, sim1 - sim0)
        host.ser.write(rp.frame(sub.topic_id, struct.pack("<f", -0.5)))
        host.pump(1.5)
        # raw = round(512 - 0.5 rad * 1024/300 deg^-1) = 414 -> (414 - 512) * 300/1024 deg
        assert host.angles[-1] == pytest.approx((414 - 512) * 300.0 / 1024.0 * 3.141592653589793 / 180.0,
                                                abs=1e-6)
        st = read_status(status)
        # 2.0 rad/s from the parameter: 2 * 60 / (2 pi) / 0.111 rpm per unit = 172 units
        assert st["moving_speed"] == "172" and st["goal_raw"] == "414"
        assert st["early_switches"] == "0" and st["checksum_errors"] == "0" and st["reply_collisions"] == "0"
        check_joint_stamps(host)
    finally:
        proc.terminate()
        proc.wait(timeout=5)


@pytest.mark.parametrize("mode, expected", [
    ("correct", {"early_switches": 0, "reply_collisions": 0, "bytes_while_rx": 0, "replies": 21}),
    ("early", {"early_switches": 21, "reply_collisions": 0, "bytes_while_rx": 0, "replies": 21}),
    ("stuck", {"early_switches": 0, "reply_collisions": 21 * 6, "bytes_while_rx": 0, "replies": 21}),
    ("notx", {"early_switches": 0, "reply_collisions": 0, "bytes_while_rx": 21 * 6, "replies": 0}),
])
def test_harness_flags_half_duplex_errors(built, tmp_path, mode, expected):
    """Bare probe programs (firmware/hil/half_duplex_probe.c) send 21 PINGs of 6 bytes in 50 ms;
    each mishandles the direction pin in one way, and the harness must count exactly that."""
    status = str(tmp_path / "status")
    elf = os.path.join(FW, "build", "probe", "half_duplex_%s.elf" % mode)
    subprocess.run([HARNESS, "--elf", elf, "--free", "--seconds", "0.05", "--status", status], check=True,
                   stdout=subprocess.DEVNULL, timeout=30)
    st = read_status(status)
    assert {k: int(st[k]) for k in expected} == expected


def _sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def test_a_full_ros_lib_rebuilds_everything_into_its_own_folder(built, tmp_path):
    """make ROS_LIB_DIR=... after a normal build compiles every object against that ros_lib, into a folder of
    its own (it used to relink the project's own objects: the same ELF). The stand-in for a generated
    ros_lib is ros_lib_mini with make_libraries.py's Mega buffer sizes (512 B) and a .cpp of its own, as the
    generated one has (time.cpp, duration.cpp)."""
    own = _sha(built)
    lib = tmp_path / "ros_lib"
    shutil.copytree(os.path.join(FW, "ros_lib_mini"), str(lib))
    header = (lib / "ros.h").read_text()
    header = header.replace("#define ROS_MINI_INPUT_SIZE 160", "#define ROS_MINI_INPUT_SIZE 512")
    header = header.replace("#define ROS_MINI_OUTPUT_SIZE 160", "#define ROS_MINI_OUTPUT_SIZE 512")
    (lib / "ros.h").write_text(header)
    (lib / "time.cpp").write_text('#include "ros/time.h"\nint ros_lib_stand_in_marker() { return 42; }\n')
    out = subprocess.run(["make", "-s", "-C", FW, "ROS_LIB_DIR=%s" % lib], check=True, stdout=subprocess.PIPE,
                         universal_newlines=True).stdout
    other = os.path.join(FW, out.split("firmware ")[-1].split(":")[0])
    assert os.path.dirname(other) != os.path.dirname(built) and os.path.isfile(other)
    folder = os.path.dirname(other)
    assert os.path.isfile(os.path.join(folder, "ros_lib", "time.cpp.o"))           # the ros_lib's own sources
    assert os.path.isfile(os.path.join(folder, "sketch", "platform_firmware.ino.o"))  # the sketch, rebuilt
    assert os.path.isfile(os.path.join(folder, "core.a"))                            # the core, rebuilt
    assert _sha(other) != own
    ram = lambda elf: section_sizes(elf)[".data"] + section_sizes(elf).get(".bss", 0)  # noqa: E731
    assert ram(other) >= ram(built) + 2 * (512 - 160)                                   # its buffers, not ours
    subprocess.run(["make", "-s", "-C", FW], check=True, stdout=subprocess.PIPE)
    assert _sha(built) == own                                                        # our ELF untouched
    shutil.rmtree(folder)
