"""Lockstep over UDP (include/emulator/lockstep_udp.hpp, emulator_msgs.lockstep_udp): a rospy
client in free mode is told each of its cycles in a datagram and acks in one, with no ROS topic
on the path; one whose datagrams do not reach the emulator acks on /lockstep after 2 s and is
held just the same. A real master, the real emulator binary, a real rospy node on loopback."""
import json
import os
import random
import re
import socket
import subprocess
import sys
import time

from conftest import EMULATOR_BIN, free_port, start_master, stop_group

PERIOD = 0.035  # s of sim time: not a whole number of the 10 ms frames

CLIENT = r"""
import json, sys, threading, time
import rospy
from emulator_msgs.lockstep import LockstepClient, due
from std_srvs.srv import Trigger
PERIOD, PAUSE_AT, AWAY_AT, CYCLE_CLOCK = %r, %r, %r, %r
rospy.init_node("udp_client")
deadline = time.time() + 30
while not rospy.get_param("/emulator/mode", "") and time.time() < deadline:
    time.sleep(0.05)
client = LockstepClient(rospy.get_name(), PERIOD, CYCLE_CLOCK)
udp = client.resolve()
print(json.dumps({"transport": "udp" if udp else "ros"}), flush=True)
nxt = PERIOD
client.cycle_done(nxt, now=0.0)
seen, asked, back = [], [], None
while len(seen) < 30 and time.time() < deadline:
    t = client.wait_cycle(nxt)        # over UDP the due, on /lockstep the clock
    seen.append(t)
    asked.append(nxt)
    time.sleep(0.002)                 # the cycle's work: free mode would run ~10 frames meanwhile
    if len(seen) == AWAY_AT:          # away for 3 s of wall time (a path follower between trips)
        client.leave()
        time.sleep(3.0)
        t, back = rospy.get_time(), len(seen)
    nxt += PERIOD
    if due(nxt, t):                   # back: the world ran on meanwhile
        nxt = t + PERIOD
    client.cycle_done(nxt, now=t)
    if len(seen) == PAUSE_AT:         # 3 s paused, the client waiting for dues that do not come
        rospy.ServiceProxy("/emulator/pause", Trigger)()
        threading.Timer(3.0, rospy.ServiceProxy("/emulator/resume", Trigger)).start()
client.leave()
print(json.dumps({"seen": seen, "asked": asked, "back": back, "transport": "udp" if client.udp else "ros"}), flush=True)
"""


GARBAGE = 300  # datagrams of random bytes sent to the endpoint while the client cycles


def endpoint(env):
    """The emulator's /emulator/lockstep_udp, once it has set it."""
    deadline = time.time() + 30
    while time.time() < deadline:
        got = subprocess.run(["rosparam", "get", "/emulator/lockstep_udp"], env=env, capture_output=True, text=True,
                             timeout=30)
        if got.returncode == 0:
            return got.stdout.strip()
        time.sleep(0.1)
    raise AssertionError("the emulator never set /emulator/lockstep_udp")


def throw_garbage(env, seed):
    """Random datagrams (1 to 200 bytes, none an ack: an ack's first four bytes are its magic) at
    the emulator's endpoint, a few at a time between the client's cycles."""
    host, port = endpoint(env).rsplit(":", 1)
    rng = random.Random(seed)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        for i in range(GARBAGE):
            data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200)))
            if data[:4] == b"ELSA":
                data = b"X" + data[1:]
            s.sendto(data, (host, int(port)))
            if i % 10 == 0:
                time.sleep(0.01)


def run(tmp_path, break_endpoint=False, garbage=False, pause_at=-1, away_at=-1, topic_only=False,
        garbage_after=False):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_IP="127.0.0.1",
               ROS_HOSTNAME="127.0.0.1", ROS_HOME=str(tmp_path))
    scene = tmp_path / "empty.yaml"
    scene.write_text("scene: {name: empty, frame_rate: 100}\n")
    master = start_master(port, env)
    emu = client = None
    try:
        subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=env, check=True, timeout=30)
        # topic_only: no UDP endpoint, and /clock thinned to 5 Hz: the client's cycles run on
        # /emulator/clock (its cycle clock), rospy's own time on the thin /clock
        extra = ["--lockstep-port", "-1", "--clock-rate", "5"] if topic_only else []
        emu = subprocess.Popen([EMULATOR_BIN, str(scene), "--mode", "free", "--lockstep-wait", "1", "--out",
                                str(tmp_path / "out")] + extra, env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
        if break_endpoint:
            # as a client on another host sees an emulator bound to loopback: nothing answers there
            endpoint(env)  # the emulator's own value first, then this one over it
            subprocess.run(["rosparam", "set", "/emulator/lockstep_udp", "127.0.0.1:%d" % free_port()], env=env,
                           check=True, timeout=30)
        cycle_clock = "/emulator/clock" if topic_only else "/clock"
        client = subprocess.Popen([sys.executable, "-c", CLIENT % (PERIOD, pause_at, away_at, cycle_clock)], env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
        if garbage:
            throw_garbage(env, seed=7)
        out, err = client.communicate(timeout=90)
        if garbage_after:
            # the client gone, then the garbage and the stop right behind it (finally: below)
            throw_garbage(env, seed=8)
        lines = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
        assert len(lines) == 2, (out, err)
        return lines[0]["transport"], lines[1], err, emu
    finally:
        for proc in (client, emu, master):
            if proc is not None:
                stop_group(proc)


def cycles_held(seen, first=PERIOD):
    """Every cycle was seen at the first frame at or after its time: the world waited for it."""
    nxt = first
    for i, t in enumerate(seen):
        assert nxt - 1e-6 <= t < nxt + 0.01 - 1e-9, "cycle %d due at %.3f seen at %.3f" % (i, nxt, t)
        nxt += PERIOD


def assert_account(emu_err):
    """The endpoint's summary: a due for each of the client's 30 cycles (and one more if the world
    reached the cycle its last ack announced before its leave came: a loaded machine), and every
    garbage datagram counted."""
    m = re.search(r" (\d+) dues sent, (\d+) datagrams dropped", emu_err)
    assert m and int(m.group(1)) in (30, 31) and int(m.group(2)) == GARBAGE, emu_err


def test_a_client_over_udp_is_told_every_cycle_and_held_for_through_garbage(tmp_path):
    first, last, err, emu = run(tmp_path, garbage=True)
    assert first == "udp" and last["transport"] == "udp", err
    assert len(last["seen"]) == 30, (last, err)
    cycles_held(last["seen"])
    emu_err = emu.stderr.read()
    # every garbage datagram counted, named with its sender and why (the first ten, then every 1000th)
    assert "lockstep over UDP (127.0.0.1:" in emu_err, emu_err
    assert_account(emu_err)
    assert "lockstep: datagram from 127.0.0.1:" in emu_err and "dropped (10 so far)" in emu_err, emu_err


def test_the_endpoint_counts_every_datagram_that_came_before_the_stop(tmp_path):
    # the garbage's last burst (nine datagrams after its last pause) was in the socket when the
    # emulator stopped and was never read: "291 datagrams dropped" in a loaded run's account
    first, last, err, emu = run(tmp_path, garbage_after=True)
    assert first == "udp" and len(last["seen"]) == 30, (last, err)
    emu_err = emu.stderr.read()
    assert_account(emu_err)


def test_a_client_over_udp_stays_on_it_through_a_pause(tmp_path):
    # no frame and no due for 3 s: the endpoint says it is there every half second, so the
    # client does not take the silence for an endpoint that is not reached
    first, last, err, emu = run(tmp_path, pause_at=10)
    assert first == "udp" and last["transport"] == "udp", err
    assert "no word from" not in err, err
    assert len(last["seen"]) == 30, (last, err)
    cycles_held(last["seen"])


def test_a_client_whose_datagrams_reach_no_one_falls_back_to_the_topic(tmp_path):
    first, last, err, emu = run(tmp_path, break_endpoint=True)
    assert first == "udp", err
    assert last["transport"] == "ros", err
    assert "no word from the emulator's lockstep endpoint" in err, err
    assert len(last["seen"]) == 30, (last, err)
    cycles_held(last["seen"])


def test_a_client_over_udp_that_leaves_and_comes_back_stays_on_it(tmp_path):
    # a client away for longer than the silence that means "not reached" (a path follower
    # between trips): the endpoint forgets it and says nothing to it meanwhile, so the silence
    # counts from its first ack back (the endpoint answers it), not across the time away
    first, last, err, emu = run(tmp_path, away_at=10)
    assert first == "udp" and last["transport"] == "udp", err
    assert "no word from" not in err, err
    seen, back = last["seen"], last["back"]
    assert len(seen) == 30 and back == 10, (last, err)
    cycles_held(seen[:back])
    # the first cycle back is at the frame the world had reached (it ran on unwaited, and the
    # client's clock may lag it); from it on, every cycle is held for again
    asked = last["asked"]
    assert seen[back] >= asked[back] - 1e-6, (last, err)
    cycles_held(seen[back + 1:], first=asked[back + 1])


def test_a_client_on_the_topic_cycles_on_every_frame_s_clock_where_clock_is_thinned(tmp_path):
    first, last, err, emu = run(tmp_path, topic_only=True)
    assert first == "ros" and last["transport"] == "ros", err
    assert len(last["seen"]) == 30, (last, err)
    cycles_held(last["seen"])
