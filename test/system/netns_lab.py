"""A lab of ROS hosts on one machine: Linux network namespaces joined by veth links to a bridge.

Each host is a namespace with one interface ``eth0`` on 10.213.0.0/24, the project's own test
network that exists only inside namespaces this module creates (nothing leaves the machine).
The bridge lives in a namespace of its own, so the machine's own network is never touched.
``cut(host)`` / ``restore(host)`` take a host's link down and up, as a WiFi drop-out does.
Needs root (``ip netns``); everything is torn down by ``close()`` or the context manager.
"""
import os
import shlex
import signal
import subprocess
import time

SUBNET = "10.213.0"
SWITCH = "agvsw"


def _ip(*args, check=True):
    return subprocess.run(["ip", *args], check=check, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


class Host:
    def __init__(self, lab, name, index):
        self.lab, self.name, self.index = lab, name, index
        self.netns = "%s-%s" % (lab.prefix, name)
        self.ip = "%s.%d" % (SUBNET, index)
        self.processes = []

    def env(self, master_ip, extra=None):
        env = dict(os.environ)
        env.update({"ROS_MASTER_URI": "http://%s:11311" % master_ip, "ROS_IP": self.ip,
                    "ROS_HOSTNAME": self.ip, "ROS_HOME": os.path.join(self.lab.log_dir, self.name)})
        env.update(extra or {})
        return env

    def popen(self, command, log_name, master_ip, extra_env=None):
        """Start ``command`` (a list) inside this host's namespace; output goes to a log file."""
        log_path = os.path.join(self.lab.log_dir, "%s-%s.log" % (self.name, log_name))
        log = open(log_path, "w")
        process = subprocess.Popen(["ip", "netns", "exec", self.netns, *command], stdout=log,
                                   stderr=subprocess.STDOUT, env=self.env(master_ip, extra_env),
                                   start_new_session=True)
        process.log_path = log_path
        self.processes.append(process)
        return process

    def run(self, command, master_ip, timeout=30.0):
        return subprocess.run(["ip", "netns", "exec", self.netns, *command], env=self.env(master_ip),
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)


class Lab:
    """``with Lab(["master", "world", "robot1"], log_dir) as lab: lab.hosts["robot1"].popen(...)``."""

    def __init__(self, host_names, log_dir, prefix="agv"):
        self.prefix, self.log_dir = prefix, log_dir
        os.makedirs(log_dir, exist_ok=True)
        self.switch = "%s-%s" % (prefix, SWITCH)
        self.hosts = {name: Host(self, name, i + 1) for i, name in enumerate(host_names)}

    def __enter__(self):
        self.close(quiet=True)
        _ip("netns", "add", self.switch)
        self._in(self.switch, "ip link add br0 type bridge && ip link set br0 up && ip link set lo up")
        for host in self.hosts.values():
            _ip("netns", "add", host.netns)
            outer = "v%s%d" % (self.prefix[:3], host.index)
            _ip("link", "add", outer, "type", "veth", "peer", "name", "eth0", "netns", host.netns)
            _ip("link", "set", outer, "netns", self.switch)
            self._in(self.switch, "ip link set %s master br0 && ip link set %s up" % (outer, outer))
            self._in(host.netns, "ip link set lo up && ip addr add %s/24 dev eth0 && ip link set eth0 up" % host.ip)
        return self

    def __exit__(self, *exc):
        self.close()

    @staticmethod
    def _in(netns, script):
        subprocess.run(["ip", "netns", "exec", netns, "sh", "-c", script], check=True)

    def cut(self, name):
        """Take host ``name``'s link down (a WiFi drop-out): it can reach nobody, nobody reaches it."""
        self._in(self.hosts[name].netns, "ip link set eth0 down")

    def restore(self, name):
        host = self.hosts[name]
        self._in(host.netns, "ip link set eth0 up && (ip addr show eth0 | grep -q %s || ip addr add %s/24 dev eth0)"
                 % (host.ip, host.ip))

    def stop_processes(self, timeout_s=10.0):
        for host in self.hosts.values():
            for process in host.processes:
                if process.poll() is None:
                    os.killpg(process.pid, signal.SIGINT)
        deadline = time.time() + timeout_s
        for host in self.hosts.values():
            for process in host.processes:
                try:
                    process.wait(max(0.1, deadline - time.time()))
                except subprocess.TimeoutExpired:
                    os.killpg(process.pid, signal.SIGKILL)
                    process.wait()

    def close(self, quiet=False):
        self.stop_processes()
        names = [h.netns for h in self.hosts.values()] + [self.switch]
        for netns in names:
            # processes left in a namespace keep it alive: kill them first
            pids = subprocess.run(["ip", "netns", "pids", netns], stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL, text=True).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            _ip("netns", "del", netns, check=False)


def shell(command):
    """A list for ``popen`` that runs ``command`` (a string) with the workspace environment."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    return ["bash", "-c", "source %s && exec %s" % (shlex.quote(os.path.join(root, "scripts", "env.sh")), command)]
