"""The firmware's rosserial client (firmware/ros_lib_mini) on the wire, in the free-running harness.

TX_STOP, sync loss after 11 s without time replies, the version-byte probe of an unconfigured
device and the parameter timeout, all in simulated time: the harness runs at SPEED times real
time (its status file, read for the simulated time, is rewritten every 0.1 s of wall time).
"""
import os
import struct
import subprocess
import time

import pytest
import serial

from rotating_platform_arduino import rosserial_protocol as rp

PKG = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FW = os.path.join(PKG, "firmware")
ELF = os.path.join(FW, "build", "platform_firmware.elf")
HARNESS = os.path.join(FW, "build", "simavr_harness")
ANGLE_ID = 125
SPEED = 5.0


def sim_time(status):
    with open(status) as f:
        return float(dict(ln.strip().split("=", 1) for ln in f if "=" in ln)["sim_time_s"])


def status_value(status, key):
    with open(status) as f:
        return dict(ln.strip().split("=", 1) for ln in f if "=" in ln)[key]


class Device:
    """The harness with the firmware, and a scripted host on its pty."""

    def __init__(self, tmp_path, seconds=60):
        self.status = str(tmp_path / "status")
        self.proc = subprocess.Popen([HARNESS, "--elf", ELF, "--speed", str(SPEED), "--status", self.status,
                                      "--seconds", str(seconds)], stdout=subprocess.PIPE, universal_newlines=True)
        line = ""
        while not line.startswith("uart0:"):
            line = self.proc.stdout.readline()
            assert line, "harness exited"
        self.ser = serial.Serial(line.split()[1], 115200, timeout=0.01)
        self.parser = rp.FrameParser()
        self.answer_time = True
        self.answer_params = True
        self.frames = []

    def pump(self, wall_s):
        end = time.time() + wall_s
        while time.time() < end:
            for tid, payload in self.parser.feed(self.ser.read(max(1, self.ser.in_waiting)), time.time()):
                self.frames.append((tid, payload))
                if tid == rp.ID_TIME and self.answer_time:
                    self.ser.write(rp.frame(rp.ID_TIME, rp.encode_time(1000, 0)))
                elif tid == rp.ID_PARAMETER_REQUEST and self.answer_params:
                    self.ser.write(rp.frame(rp.ID_PARAMETER_REQUEST, rp.encode_param_response(3.0)))

    def pump_sim(self, sim_s, max_wall_s=30.0):
        """Pumps until sim_s simulated seconds have passed."""
        t0, end = sim_time(self.status), time.time() + max_wall_s
        while sim_time(self.status) - t0 < sim_s and time.time() < end:
            self.pump(0.05)

    def count(self, tid, since=0):
        return sum(1 for t, _ in self.frames[since:] if t == tid)

    def close(self):
        self.proc.terminate()
        self.proc.wait(timeout=5)


@pytest.fixture()
def device(tmp_path):
    subprocess.run(["make", "-s", "-C", FW], check=True, stdout=subprocess.PIPE)
    d = Device(tmp_path)
    time.sleep(0.2)
    yield d
    d.close()


def test_unconfigured_device_is_silent_then_tx_stop_stops_publishing(device):
    device.pump_sim(1.0)
    assert device.count(ANGLE_ID) == 0          # no topic request yet: nothing published
    device.ser.write(rp.TOPIC_REQUEST)
    device.pump_sim(2.0)  # 100 expected; the status file's sim time is 0.5 s coarse
    assert device.count(ANGLE_ID) >= 40
    device.ser.write(rp.TX_STOP)
    device.pump(0.3)                            # frames already on their way
    n = len(device.frames)
    device.pump_sim(3.0)
    assert device.count(ANGLE_ID, n) == 0
    assert device.count(rp.ID_TIME, n) == 0     # no time requests while unconfigured
    device.ser.write(rp.TOPIC_REQUEST)
    device.pump_sim(2.0)  # 100 expected; the status file's sim time is 0.5 s coarse
    assert device.count(ANGLE_ID, n) >= 40


def test_time_requests_every_2_5_s_and_sync_loss_after_11_s(device):
    device.ser.write(rp.TOPIC_REQUEST)
    device.pump_sim(0.5)
    n = len(device.frames)
    device.pump_sim(10.0)
    assert device.count(rp.ID_TIME, n) in (3, 4, 5)  # every 2.5 s of simulated time
    device.answer_time = False
    n = len(device.frames)
    device.pump_sim(10.0)
    assert device.count(ANGLE_ID, n) >= 400           # still configured within 11 s
    device.pump_sim(3.0)
    n = len(device.frames)
    device.pump_sim(2.0)
    assert device.count(ANGLE_ID, n) == 0             # 11 s without a reply: unconfigured
    device.answer_time = True
    device.ser.write(rp.TOPIC_REQUEST)
    device.pump_sim(2.0)  # 100 expected; the status file's sim time is 0.5 s coarse
    assert device.count(ANGLE_ID, n) >= 40


def test_wrong_version_byte_makes_an_unconfigured_device_announce_itself(device):
    device.pump_sim(0.5)
    assert device.count(rp.ID_TIME) == 0
    device.ser.write(b"\xff\xfd")   # 0xff then a groovy-era / wrong version byte
    device.pump_sim(0.5)
    assert device.count(rp.ID_TIME) == 1


def test_missing_parameter_times_out_and_the_default_speed_is_used(device):
    device.answer_params = False
    device.ser.write(rp.TOPIC_REQUEST)
    device.pump_sim(2.0)
    logs = [rp.decode_log(p) for t, p in device.frames if t == rp.ID_LOG]
    assert (rp.LOG_WARN, "Failed to get param: timeout expired") in logs
    assert any(level == rp.LOG_WARN and "built-in default" in text for level, text in logs)
    # 3.0 rad/s default: 3 * 60 / (2 pi) / 0.111 = 258 units
    assert status_value(device.status, "moving_speed") == "258"


def test_goal_angle_frame_with_bad_checksum_is_ignored(device):
    device.ser.write(rp.TOPIC_REQUEST)
    device.pump_sim(0.5)
    bad = bytearray(rp.frame(100, struct.pack("<f", 1.0)))
    bad[-1] ^= 0x01
    device.ser.write(bytes(bad))
    device.pump_sim(1.0)
    assert status_value(device.status, "goal_raw") == "512"
    device.ser.write(rp.frame(100, struct.pack("<f", 1.0)))
    device.pump_sim(1.0)
    assert status_value(device.status, "goal_raw") == str(round(512 + 57.29577951 * 1024 / 300))
