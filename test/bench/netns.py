"""A second host on this machine: a network namespace joined to this one by a veth pair, for the
paper's remote motion-control PC (its robots were driven over a switched 100 Mb/s network).
A process started in it has its own network stack, so what it sends crosses a link, not
loopback. The link's two ends get addresses of a private /30 that only this pair uses, and the
whole thing goes when the context ends (also when the benchmark fails).

    with RemoteHost(rate="100mbit") as host:
        ... emulator listens on host.local_address ...
        subprocess.run(host.command([python, driver, "--host", host.local_address]))

Needs root (CAP_NET_ADMIN) and iproute2; `available()` says whether it can be made here, and why
not. `rate` shapes both directions with a token bucket (tc's tbf), where tc is installed.
"""
import os
import shutil
import subprocess


def _ip(*args, check=True):
    return subprocess.run(["ip", *args], capture_output=True, text=True, check=check)


class RemoteHost:
    def __init__(self, rate=None):
        tag = os.getpid() % 100000
        self.name = "emu_ctl_%d" % tag
        self.local_if, self.remote_if = "emv%da" % tag, "emv%db" % tag
        # 10.231.a.b/30 from the pid: two benchmarks running at once get different links
        block = 4 * (tag % 16384)
        net = "10.231.%d.%d" % (block // 256, block % 256)
        base = net.rsplit(".", 1)[0]
        self.local_address = "%s.%d" % (base, block % 256 + 1)
        self.remote_address = "%s.%d" % (base, block % 256 + 2)
        self.rate = rate
        self.shaped = False

    @staticmethod
    def available():
        """(True, '') if a namespace can be made here, else (False, why)."""
        if not shutil.which("ip"):
            return False, "iproute2's ip is not installed"
        if os.geteuid() != 0:
            return False, "making a network namespace needs root"
        probe = "emu_probe_%d" % os.getpid()
        r = _ip("netns", "add", probe, check=False)
        if r.returncode != 0:
            return False, "ip netns add: " + r.stderr.strip()
        _ip("netns", "del", probe, check=False)
        return True, ""

    def __enter__(self):
        try:
            _ip("netns", "add", self.name)
            _ip("link", "add", self.local_if, "type", "veth", "peer", "name", self.remote_if, "netns", self.name)
            _ip("addr", "add", self.local_address + "/30", "dev", self.local_if)
            _ip("link", "set", self.local_if, "up")
            self._in_ns("ip", "addr", "add", self.remote_address + "/30", "dev", self.remote_if)
            self._in_ns("ip", "link", "set", self.remote_if, "up")
            self._in_ns("ip", "link", "set", "lo", "up")
            if self.rate and shutil.which("tc"):
                self.shaped = self._shape(["tc"], self.local_if) and self._shape(self.command(["tc"]), self.remote_if)
        except subprocess.CalledProcessError as e:
            self.__exit__(None, None, None)
            raise RuntimeError("could not make the remote host's namespace: %s: %s"
                               % (" ".join(e.cmd), (e.stderr or "").strip()))
        return self

    def __exit__(self, *exc):
        _ip("link", "del", self.local_if, check=False)  # takes its peer with it
        _ip("netns", "del", self.name, check=False)

    def _shape(self, tc, dev):
        """The rate on dev's way out: a token bucket (netem is not in every kernel)."""
        return subprocess.run(tc + ["qdisc", "add", "dev", dev, "root", "tbf", "rate", self.rate, "burst", "64kb",
                                    "latency", "50ms"], capture_output=True).returncode == 0

    def _in_ns(self, *cmd, check=True):
        return subprocess.run(["ip", "netns", "exec", self.name, *cmd], capture_output=True, text=True, check=check)

    def command(self, argv):
        """argv, run on the remote host."""
        return ["ip", "netns", "exec", self.name, *argv]

    def describe(self):
        shaped = ", %s each way" % self.rate if self.shaped else ""
        return "netns %s, veth %s <-> %s%s" % (self.name, self.local_address, self.remote_address, shaped)
