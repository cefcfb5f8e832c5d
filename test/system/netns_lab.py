"""A lab of ROS hosts on one machine: Linux network namespaces joined by veth links to a bridge.

Each host is a namespace with one interface ``eth0`` on 10.213.0.0/24 (its ROS_IP 10.213.0.N), the
project's own test network that exists only inside namespaces this module creates (nothing leaves
the machine). The bridges live in a namespace of their own, so the machine's own network is never
touched. ``cut(host)`` / ``restore(host)`` take a host's ``eth0`` down and up, as a WiFi drop-out does.

The physical world (optional, ``world=(hub, peers)``): in the simulator the hub (the world node's
host) and each robot host exchange the robots' true states (/sim/robot_state, /sim/world_state) as
ROS topics, but what they stand for is light and contact, which no WiFi drop-out cuts. So the hub
and each peer get a second interface ``phys0`` on 10.214.0.0/24 (a second bridge), their ROS_IP also
as a /32 on ``lo`` (it stays a local address whatever ``eth0`` does), and one host route each way:
peer -> hub's ROS_IP and hub -> peer's ROS_IP via ``phys0``. Only hub <-> peer traffic takes that
path (the hub does not forward, ``ip_forward`` 0); peer <-> peer and anything <-> a host without
``phys0`` (the master) still goes over ``eth0`` and is cut with it. ``cut`` never touches ``phys0``.
Run only the simulator's physics between the hub and the robots: any other topic between those two
hosts would survive a cut that a real robot's WiFi drop-out would not.

Needs root (``ip netns``); everything is torn down by ``close()`` or the context manager.
"""
import os
import shlex
import signal
import subprocess
import time

SUBNET = "10.213.0"
PHYS_SUBNET = "10.214.0"
SWITCH = "agvsw"


def _ip(*args, check=True):
    return subprocess.run(["ip", *args], check=check, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


class Host:
    def __init__(self, lab, name, index):
        self.lab, self.name, self.index = lab, name, index
        self.netns = "%s-%s" % (lab.prefix, name)
        self.ip = "%s.%d" % (SUBNET, index)
        self.phys_ip = "%s.%d" % (PHYS_SUBNET, index)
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
    """``with Lab(["master", "lab", "robot1"], log_dir, world=("lab", ["robot1"])) as lab:
    lab.hosts["robot1"].popen(...)``; ``world`` (optional): the physical channel, see the module."""

    def __init__(self, host_names, log_dir, prefix="agv", world=None):
        self.prefix, self.log_dir = prefix, log_dir
        os.makedirs(log_dir, exist_ok=True)
        self.switch = "%s-%s" % (prefix, SWITCH)
        self.hosts = {name: Host(self, name, i + 1) for i, name in enumerate(host_names)}
        self.world_hub, self.world_peers = (world[0], tuple(world[1])) if world else (None, ())
        unknown = {self.world_hub, *self.world_peers} - set(self.hosts) - {None}
        if unknown or self.world_hub in self.world_peers:
            raise ValueError("world=(hub, peers) must name distinct hosts of the lab, got %r" % (world,))

    def __enter__(self):
        self.close(quiet=True)
        _ip("netns", "add", self.switch)
        self._in(self.switch, "ip link set lo up && ip link add br0 type bridge && ip link set br0 up"
                              " && ip link add br1 type bridge && ip link set br1 up")
        for host in self.hosts.values():
            _ip("netns", "add", host.netns)
            self._link(host, "v", "eth0", "br0")
            self._in(host.netns, "ip link set lo up && ip addr add %s/24 dev eth0 && ip link set eth0 up" % host.ip)
        if self.world_hub is not None:
            self._physical_world()
        return self

    def _link(self, host, tag, name, bridge):
        """A veth pair: ``name`` in the host's namespace, the other end on ``bridge`` of the switch."""
        outer = "%s%s%d" % (tag, self.prefix[:8], host.index)  # <= 15 characters, distinct per lab prefix
        _ip("link", "add", outer, "type", "veth", "peer", "name", name, "netns", host.netns)
        _ip("link", "set", outer, "netns", self.switch)
        self._in(self.switch, "ip link set %s master %s && ip link set %s up" % (outer, bridge, outer))

    def _physical_world(self):
        """``phys0`` on hub and peers, ROS_IP/32 on ``lo``, host routes hub <-> each peer only (module doc)."""
        hub = self.hosts[self.world_hub]
        for host in (hub,) + tuple(self.hosts[n] for n in self.world_peers):
            self._link(host, "p", "phys0", "br1")
            self._in(host.netns, "ip addr add %s/24 dev phys0 && ip link set phys0 up && ip addr add %s/32 dev lo"
                     % (host.phys_ip, host.ip))
        for peer in (self.hosts[n] for n in self.world_peers):
            self._in(peer.netns, "ip route add %s/32 via %s dev phys0 src %s" % (hub.ip, hub.phys_ip, peer.ip))
            self._in(hub.netns, "ip route add %s/32 via %s dev phys0 src %s" % (peer.ip, peer.phys_ip, hub.ip))

    def __exit__(self, *exc):
        self.close()

    @staticmethod
    def _in(netns, script):
        subprocess.run(["ip", "netns", "exec", netns, "sh", "-c", script], check=True)

    def cut(self, name):
        """Take host ``name``'s ``eth0`` down (a WiFi drop-out): it can reach nobody, nobody reaches it,
        except over ``phys0`` (the simulated physical world, hub <-> peer only), which stays up."""
        self._in(self.hosts[name].netns, "ip link set eth0 down")

    def restore(self, name):
        host = self.hosts[name]
        self._in(host.netns, "ip link set eth0 up && (ip addr show eth0 | grep -q 'inet %s/' || "
                             "ip addr add %s/24 dev eth0)" % (host.ip, host.ip))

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
