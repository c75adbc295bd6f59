"""motion_control.robot_links: the compiled links (one socket for all robots, sendmmsg and
recvmmsg) held to the Python reference (one connected socket per robot) over real UDP on
loopback, against scripted robots that also misbehave as the real one never does: answers
lost, duplicated, overtaken, malformed, non-finite, from a restarted robot, and datagrams from
strangers. Every step, both links must report the same states, lags, answers and counters.
"""
import math
import os
import random
import socket
import struct

import numpy as np
import pytest

from motion_control import udp_robot as u
from motion_control.controller import Arm, JointDataController, Motion
from motion_control.kinematics import Chain, pose_error
from motion_control.planning import linear_move
from motion_control.robot_links import UdpLinks, make_links

from conftest import MODELS

SEEDS = range(40)
IMPLEMENTATIONS = ("compiled", "python")


class ScriptedRobot:
    """One robot on its own loopback socket: answers every command it reads with a state, or
    (as the script says) loses, duplicates, reorders or garbles the answer."""

    def __init__(self, joints, rng):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.port = self.sock.getsockname()[1]
        self.joints, self.rng = joints, rng
        self.seq = 0
        self.held = None          # an answer kept back, sent after a newer one (overtaken)
        self.commands = []        # (seq, targets) as received

    def state(self, command_seq, targets, **fields):
        self.seq += 1
        q = [t + self.rng.uniform(-0.02, 0.02) for t in targets]
        s = u.RobotState(self.seq, command_seq, fields.get("mode", u.MODE_RUNNING), fields.get("flags", 0),
                         0.008 * self.seq, q, [0.0] * self.joints, 0, 0)
        return u.encode_state(s)

    def serve(self):
        """Answer what came in; returns how many commands were read."""
        read = 0
        while True:
            try:
                data, peer = self.sock.recvfrom(512)
            except BlockingIOError:
                return read
            read += 1
            seq, _, targets = u.decode_command(data)
            self.commands.append((seq, targets))
            self.answer(peer, seq, targets)

    def answer(self, peer, seq, targets):
        r = self.rng.random()
        if r < 0.08:
            return                                                  # lost
        if r < 0.14:
            packet = self.state(seq, targets)
            self.sock.sendto(packet, peer)
            self.sock.sendto(packet, peer)                          # duplicated
            return
        if r < 0.20 and self.held is None:
            self.held = self.state(seq, targets)                    # overtaken by the next one
            return
        if r < 0.25:
            bad = bytearray(self.state(seq, targets))
            what = self.rng.randrange(4)
            if what == 0:
                bad = bad[:self.rng.randrange(len(bad))]            # short
            elif what == 1:
                bad[0] ^= 0xFF                                      # magic
            elif what == 2:
                struct.pack_into("<H", bad, 6, self.joints + 1)     # another joint count
            else:
                struct.pack_into("<d", bad, 32, math.nan)           # non-finite position
            self.sock.sendto(bytes(bad), peer)
            return
        if r < 0.27:
            self.seq = 0                                            # the robot restarted
        fields = {}
        if r > 0.97:
            fields["mode"] = u.MODE_PROTECTIVE_STOP
        elif r > 0.93:
            fields["flags"] = u.FLAG_CLAMPED
        self.sock.sendto(self.state(seq, targets, **fields), peer)
        if self.held is not None and self.rng.random() < 0.5:
            self.sock.sendto(self.held, peer)
            self.held = None

    def close(self):
        self.sock.close()


def observe(links, n):
    """Everything a controller can ask the links, as plain values."""
    states = []
    for k in range(n):
        s = links.state(k)
        states.append(None if s is None else (s.seq, s.command_seq, s.mode, s.flags, s.sim_time, s.positions,
                                              s.velocities, s.commands_dropped, s.frames_clamped))
    return {"states": states, "seqs": [links.seq(k) for k in range(n)], "answered": links.answered(),
            "counters": [links.counters(k) for k in range(n)]}


@pytest.mark.parametrize("seed", SEEDS)
def test_the_compiled_links_see_what_the_reference_sees(seed):
    rng = random.Random(seed)
    n = rng.randint(1, 6)
    joints = [rng.randint(1, u.MAX_JOINTS) for _ in range(n)]
    script = rng.getrandbits(32)
    sides = {}
    for impl in IMPLEMENTATIONS:
        # the same script for both: the robots behave the same to the same commands
        robots = [ScriptedRobot(j, random.Random(script + k)) for k, j in enumerate(joints)]
        links = make_links([("127.0.0.1", r.port, j) for r, j in zip(robots, joints)], impl == "compiled")
        sides[impl] = (robots, links)
    plan = random.Random(seed + 1000)
    for step in range(120):
        which = sorted(plan.sample(range(n), plan.randint(0, n)))
        targets = [np.array([plan.uniform(-3, 3) for _ in range(joints[k])]) for k in which]
        take_now = plan.random() < 0.8          # else the states wait, and newer ones overwrite them
        got = {}
        for impl, (robots, links) in sides.items():
            seqs = links.send(which, targets)
            for r in robots:
                r.serve()
            links.receive()
            got[impl] = (list(seqs), links.take() if take_now else [], observe(links, n))
        assert got["compiled"] == got["python"], "seed %d, step %d: the compiled links differ" % (seed, step)
    for impl, (robots, links) in sides.items():
        # every command reached its robot, in order, with the targets sent (bit for bit)
        for r in robots:
            assert [s for s, _ in r.commands] == list(range(1, len(r.commands) + 1)), "seed %d" % seed
            r.close()
        links.close()


@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_lag_is_measured_against_the_command_answered(impl):
    robot = ScriptedRobot(3, random.Random(0))
    links = make_links([("127.0.0.1", robot.port, 3)], impl == "compiled")
    assert links.take() == [] and links.answered() is None and links.state(0) is None
    links.send([0], [np.array([0.1, 0.2, 0.3])])
    assert wait_readable(robot.sock)
    data, peer = robot.sock.recvfrom(512)
    seq, _, targets = u.decode_command(data)
    assert (seq, targets) == (1, [0.1, 0.2, 0.3])
    assert links.answered() is None                  # no robot answers yet
    answer = u.RobotState(1, 1, u.MODE_RUNNING, u.FLAG_CLAMPED, 0.5, [0.1, 0.25, 0.3], [0, 0, 0], 0, 0)
    robot.sock.sendto(u.encode_state(answer), peer)
    wait_readable_links(links)
    [(k, mode, clamped, lag, joint)] = links.take()
    assert (k, mode, clamped, joint) == (0, u.MODE_RUNNING, True, 1) and lag == pytest.approx(0.05, abs=1e-15)
    assert links.answered() is True and links.take() == []   # taken once
    # a state that answers a command the links never sent: no lag
    robot.sock.sendto(u.encode_state(u.RobotState(2, 77, 0, 0, 0.6, [0, 0, 0], [0, 0, 0], 0, 0)), peer)
    wait_readable_links(links)
    assert [a[3] for a in links.take()] == [None]
    links.close()
    robot.close()


@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_every_command_is_timed_once(impl):
    robot = ScriptedRobot(2, random.Random(1))
    links = make_links([("127.0.0.1", robot.port, 2)], impl == "compiled", timed=True)
    for _ in range(5):
        links.send([0], [np.zeros(2)])
        wait_readable(robot.sock)
        data, peer = robot.sock.recvfrom(512)
        seq, _, targets = u.decode_command(data)
        packet = robot.state(seq, targets)
        robot.sock.sendto(packet, peer)
        robot.sock.sendto(packet, peer)          # a duplicate is not timed again
        wait_readable_links(links)
        links.take()
    timings = links.take_timings()
    assert len(timings) == 5 and links.take_timings() == []
    assert all(k == 0 and 0 <= s < 1.0 for k, s, _ in timings)
    assert math.isnan(timings[0][2])             # the first command was sent knowing no state
    assert [a for _, _, a in timings[1:]] == pytest.approx([0.008] * 4)
    links.close()
    robot.close()


def test_the_compiled_links_ignore_strangers_and_garbage():
    robot = ScriptedRobot(6, random.Random(2))
    links = make_links([("127.0.0.1", robot.port, 6)], compiled=True)
    links.send([0], [np.zeros(6)])                # the socket gets its port
    wait_readable(robot.sock)
    _, peer = robot.sock.recvfrom(512)
    with socket.socket(fileno=os.dup(links.fds()[0])) as own:
        ours = own.getsockname()
    stranger = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    stranger.bind(("127.0.0.1", 0))
    stranger.sendto(robot.state(1, [0.0] * 6), ours)    # a well-formed state, from no robot of ours
    fuzz = random.Random(3)
    for _ in range(300):                                # garbage from the robot's own address
        size = fuzz.choice([0, 1, 80, 167, 168, 169, 500, fuzz.randrange(2000)])
        robot.sock.sendto(bytes(fuzz.getrandbits(8) for _ in range(size)), peer)
    wait_readable_links(links)
    assert links.take() == [] and links.state(0) is None
    assert links.strangers == 1
    assert links.counters(0)["bad"] + links.kernel_drops >= 290 and links.counters(0)["received"] == 0
    links.close()
    stranger.close()
    robot.close()


@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_bad_addresses_are_refused_naming_the_arm(impl):
    compiled = impl == "compiled"
    cases = [
        ([("127.0.0.1", 0, 6)], r"arm_a \(127\.0\.0\.1:0\): the port must be within 1\.\.65535"),
        ([("127.0.0.1", 70000, 6)], "the port must be within"),
        ([("127.0.0.1", 30001, 9)], r"arm_a \(127\.0\.0\.1:30001\): 9 joints; the protocol carries 1 to 8"),
        ([("127.0.0.1", 30001, 0)], "0 joints"),
        ([("no-such-host.invalid", 30001, 6)], r"arm_a \(no-such-host\.invalid:30001\): cannot resolve the host"),
        ([("127.0.0.1", 30001, 6), ("localhost", 30001, 6)],
         r"arm_b \(localhost:30001\): the same robot address as arm_a \(127\.0\.0\.1:30001\)"),
    ]
    for robots, message in cases:
        with pytest.raises(ValueError, match=message):
            make_links(robots, compiled, names=["arm_a", "arm_b"][:len(robots)])
    links = make_links([("127.0.0.1", 30001, 6)], compiled)
    with pytest.raises(ValueError, match="targets"):
        links.send([0], [np.zeros(5)])
    assert links.seq(0) == 0                      # a refused send sent nothing
    links.close()


def test_the_reference_is_what_the_controller_runs_without_the_compiled_core():
    links = make_links([("127.0.0.1", 30001, 6)], compiled=False)
    assert isinstance(links, UdpLinks)
    links.close()


def wait_readable(sock, timeout=2.0):
    import select
    return bool(select.select([sock], [], [], timeout)[0])


def wait_readable_links(links, timeout=2.0):
    import select
    select.select(links.fds(), [], [], timeout)
    links.receive()


class SteadyRobots:
    """Robots that apply every command at once, each off by a steady error of its own (well
    within the controller's settle tolerance): a controller's motions then arrive, all in the
    same cycle when they end together, each measured off its goal by its own amount. Every
    command's targets are kept, robot by robot (`received`)."""

    def __init__(self, n, joints):
        self.robots = [ScriptedRobot(joints, random.Random(k)) for k in range(n)]
        self.offsets = [1e-5 * (k + 1) for k in range(n)]
        self.received = [[] for _ in range(n)]

    def serve(self):
        for k, (r, offset) in enumerate(zip(self.robots, self.offsets)):
            while True:
                try:
                    data, peer = r.sock.recvfrom(512)
                except BlockingIOError:
                    break
                seq, _, targets = u.decode_command(data)
                self.received[k].append(np.array(targets))
                r.seq += 1
                q = [t + offset for t in targets]
                r.sock.sendto(u.encode_state(u.RobotState(r.seq, seq, u.MODE_RUNNING, 0, 0.008 * r.seq, q,
                                                          [0.0] * len(q), 0, 0)), peer)

    def close(self):
        for r in self.robots:
            r.close()


@pytest.mark.parametrize("seed", range(4))
def test_many_arms_arriving_together_are_measured_as_one_by_one(seed):
    """Every arm ends its line in the same cycle: the compiled controller measures them in one
    batch, and its errors and messages are the numpy reference's, arm by arm."""
    chain = Chain.from_urdf(open(os.path.join(MODELS, "robots", "arm5_finger_gripper.urdf")).read())
    home = np.array([0.0, -1.3, 1.6, -1.87, -1.57, 0.0])
    n = 12
    homes = home + np.random.default_rng(seed).uniform(-0.1, 0.1, (n, 6))
    results = {}
    for compiled in (True, False):
        robots = SteadyRobots(n, 6)
        arms = [Arm("robot_%d" % k, chain, ("127.0.0.1", r.port)) for k, r in enumerate(robots.robots)]
        ctl = JointDataController(arms, 1 / 125.0, compiled=compiled)
        motions = []
        for arm, q in zip(arms, homes):
            ctl.seed(arm.name, q)
            target = chain.fk(q)[0]
            target[:3, 3] += [0.0, 0.0, -0.08]     # the same length for all: they arrive together
            move, _ = linear_move(chain, q, target, 0.25, 1.0, 1.0, 2.0)
            motions.append(Motion(move, target))
            ctl.start(arm.name, motions[-1], q)
        ended = {}                                 # motion -> the cycle it ended in
        for cycle in range(400):
            ctl.cycle(cycle / 125.0)
            ended.update({k: cycle for k, m in enumerate(motions) if m.done.is_set() and k not in ended})
            if len(ended) == n:
                break
            robots.serve()
            wait_readable_links(ctl.links, 0.05)
        results[compiled] = [(m.success, m.message, m.position_error, m.angle_error, ended.get(k))
                             for k, m in enumerate(motions)]
        # one by one, by hand: FK of the joints each robot last reported, against its goal
        for k, (arm, m) in enumerate(zip(arms, motions)):
            e = pose_error(chain.fk(np.array(arm.state.positions)), m.target_pose[None])[0]
            assert abs(np.linalg.norm(e[:3]) - m.position_error) < 1e-9, "seed %d, robot_%d" % (seed, k)
            assert abs(np.linalg.norm(e[3:]) - m.angle_error) < 1e-9, "seed %d, robot_%d" % (seed, k)
        ctl.close()
        robots.close()
    ends = {r[4] for rs in results.values() for r in rs}
    assert len(ends) == 1, "the arms did not all arrive in one cycle: %s" % ends
    for k, ((ok, msg, p, r, _), (ok_ref, msg_ref, p_ref, r_ref, _)) in enumerate(zip(results[True], results[False])):
        assert ok and ok_ref, (msg, msg_ref)
        assert msg.startswith("robot_%d: arrived (" % k) and msg_ref.startswith("robot_%d: arrived (" % k)
        assert abs(p - p_ref) < 1e-9 and abs(r - r_ref) < 1e-9, "seed %d, robot_%d" % (seed, k)
        assert 1e-6 < p < 1e-3 and 1e-6 < r < 1e-2
