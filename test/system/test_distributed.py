"""The demonstrator deployed on two hosts in the ROS sense: the emulator (and the master) in one
network namespace, every controller in another, joined by a veth pair on loopback addresses
(127.77.0.1 and 127.77.0.2, nothing leaves the machine). The production control, the motion
control's UDP to the robots and the AGV navigation all cross the link, and the short order list
runs to completion, in free mode: the emulator waits for the motion controller's acks that come
over the link. Needs root and iproute2 (the CI runs as root); skipped otherwise."""
import json
import os
import shutil
import signal
import subprocess
import time

import pytest

import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from conftest import ROOT, stop_group as stop  # noqa: E402

sys.path.insert(0, os.path.join(ROOT, "test", "rostest"))
from demonstrator_checks import problems, read_events  # noqa: E402

# With pytest-xdist (scripts/test runs two workers), the benchmarks' smoke runs and the distributed
# demonstrator take turns on one: they start plants with the demonstrator's fixed robot ports, and
# network namespaces of fixed names.
pytestmark = pytest.mark.xdist_group("plant")

HOSTS = {"plant": "127.77.0.1", "control": "127.77.0.2"}
MASTER_PORT = 11677


def sh(*cmd):
    subprocess.run(cmd, check=True, capture_output=True, text=True)


@pytest.fixture
def two_hosts():
    if os.geteuid() != 0 or not shutil.which("ip"):
        pytest.skip("needs root and iproute2 for network namespaces")
    tag = str(os.getpid())
    ns = {h: "emu_%s_%s" % (h, tag) for h in HOSTS}
    veth = {"plant": "vp" + tag[-6:], "control": "vc" + tag[-6:]}
    try:
        for h in HOSTS:
            sh("ip", "netns", "add", ns[h])
        sh("ip", "link", "add", veth["plant"], "type", "veth", "peer", "name", veth["control"])
        for h, addr in HOSTS.items():
            ex = ["ip", "netns", "exec", ns[h]]
            sh("ip", "link", "set", veth[h], "netns", ns[h])
            sh(*ex, "sysctl", "-qw", "net.ipv4.conf.all.route_localnet=1")
            sh(*ex, "ip", "link", "set", "lo", "up")
            # 127.0.0.0/8 is all local by default: keep only 127.0.0.1, so that the other
            # host's 127.77.0.x goes out through the veth
            sh(*ex, "ip", "route", "del", "local", "127.0.0.0/8", "dev", "lo", "table", "local")
            sh(*ex, "ip", "route", "replace", "local", "127.0.0.1/32", "dev", "lo", "table", "local")
            sh(*ex, "ip", "addr", "add", addr + "/24", "dev", veth[h])
            sh(*ex, "ip", "link", "set", veth[h], "up")
        yield ns
    finally:
        for h in HOSTS:  # nothing may outlive the test in a namespace
            pids = subprocess.run(["ip", "netns", "pids", ns[h]], capture_output=True, text=True).stdout.split()
            for pid in pids:
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            subprocess.run(["ip", "netns", "del", ns[h]], capture_output=True)


def start(ns, host, cmd, log):
    # ROS_HOSTNAME names this host's address, and ROS_IP must not be set: roscpp, given a ROS_IP
    # in 127/8, binds its TCPROS server to 127.0.0.1 alone and refuses every other peer, so the
    # emulator's /clock and the planner's service would be out of reach from the other host
    env = dict(os.environ, ROS_HOSTNAME=HOSTS[host], ROS_MASTER_URI="http://%s:%d" % (HOSTS["plant"], MASTER_PORT))
    env.pop("ROS_IP", None)
    env["ROS_HOME"] = os.path.join(os.path.dirname(log), "ros_home_" + host)
    return subprocess.Popen(["ip", "netns", "exec", ns[host]] + cmd, env=env, stdout=open(log, "w"),
                            stderr=subprocess.STDOUT, start_new_session=True)


def test_the_demonstrator_runs_with_its_controllers_on_another_host(two_hosts, tmp_path):
    out = str(tmp_path / "run")
    procs = []
    try:
        procs.append(start(two_hosts, "plant", ["roscore", "-p", str(MASTER_PORT)], str(tmp_path / "master.log")))
        time.sleep(3.0)
        procs.append(start(two_hosts, "plant", ["roslaunch", "production_control", "plant.launch", "out:=" + out],
                           str(tmp_path / "plant.log")))
        time.sleep(3.0)
        ctl = start(two_hosts, "control", ["roslaunch", "production_control", "control.launch",
                                           "robots_host:=" + HOSTS["plant"],
                                           "max_sim_time:=900", "out:=" + out], str(tmp_path / "control.log"))
        procs.append(ctl)
        end = os.path.join(out, "run_end.json")
        deadline = time.time() + 700
        while time.time() < deadline and not os.path.exists(end) and ctl.poll() is None:
            time.sleep(2.0)
        assert os.path.exists(end), "no run end; control log:\n" + open(str(tmp_path / "control.log")).read()[-3000:]
        result = json.load(open(end))
        assert result["why"] == "orders done", result
        assert result["status"]["done"] == result["status"]["total"] == 6
        events = read_events(os.path.join(out, "events.jsonl"))
        # the robots' motion control reached them over the link, from the control host
        clients = {e["device"]: e["address"] for e in events if e["event"] == "udp_client"}
        assert set(clients) == {"loader_1", "loader_2", "unloader_1", "unloader_2"}, clients
        assert all(a.startswith(HOSTS["control"] + ":") for a in clients.values()), clients
        assert problems(events, 6) == []
    finally:
        for p in reversed(procs):
            stop(p)
