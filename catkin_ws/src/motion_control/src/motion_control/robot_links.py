"""The controller's links to all its robots, as one object: every cycle's commands out, every
answer in, the newest state per robot and its lag against the command it answers.

Two implementations with the same methods:
- `motion_control._link_core.RobotLinks` (compiled, the default): one socket for all robots,
  a cycle's commands in one sendmmsg, the answers read with recvmmsg;
- `UdpLinks` here, the reference: one connected socket per robot (`UdpRobot`). The tests hold
  the compiled links to it (same states, lags, counters, same joints commanded).

Methods: `len()`, `fds()` (what to wait on), `send(robots, targets)` -> sequence numbers,
`receive(fd=None)` -> whether a newer state came, `take()` -> (robot, mode, clamped, lag,
lag_joint) for every robot with a state not taken yet (lag None when the command it answers is
not among the last RECENT sent), `state(robot)`, `seq(robot)`, `answered()` (None when no robot
answers), `counters(robot)`, `take_timings()` -> (robot, seconds from send to answer, sim time
from the newest state known at the send to the answer's), `close()`.
"""
import math
import socket
import time

from .udp_robot import MAX_JOINTS, UdpRobot

RECENT = 64   # commands remembered per robot, for the answers' lag


def make_links(robots, compiled=True, timed=False, names=()):
    """robots: [(host, port, joints)]. timed: keep every answered command's timing (benchmarks).
    names: the arms' names, for the errors (else "robot <index>")."""
    if compiled:
        from . import _link_core
        return _link_core.RobotLinks(robots, timed, list(names))
    return UdpLinks(robots, timed, names)


def check_addresses(robots, names=()):
    """What the compiled links refuse, refused the same way: a port or joint count out of range,
    a host that does not resolve, and two arms commanding one robot."""
    seen = {}
    for k, (host, port, joints) in enumerate(robots):
        where = "%s (%s:%d)" % (names[k] if names else "robot %d" % k, host, port)
        if not 1 <= port <= 65535:
            raise ValueError("%s: the port must be within 1..65535" % where)
        if not 1 <= joints <= MAX_JOINTS:
            raise ValueError("%s: %d joints; the protocol carries 1 to %d" % (where, joints, MAX_JOINTS))
        try:
            address = (socket.gethostbyname(host), port)
        except OSError as e:
            raise ValueError("%s: cannot resolve the host: %s" % (where, e)) from None
        if address in seen:
            raise ValueError("%s: the same robot address as %s (two arms cannot command one robot)"
                             % (where, seen[address]))
        seen[address] = where


class UdpLinks:
    """The reference: one UdpRobot per robot."""

    def __init__(self, robots, timed=False, names=()):
        check_addresses(robots, names)
        self._robots = [UdpRobot(host, port, joints) for host, port, joints in robots]
        self._recent = [{} for _ in robots]       # seq -> [targets, wall time, sim time known, not timed yet]
        self._by_fd = {r.sock.fileno(): k for k, r in enumerate(self._robots)}
        self._timings = []
        if timed:
            for k, r in enumerate(self._robots):
                r.on_state = lambda state, k=k: self._time(k, state)

    def __len__(self):
        return len(self._robots)

    def fds(self):
        return list(self._by_fd)

    def send(self, robots, targets):
        seqs = []
        for k, t in zip(robots, targets):
            r = self._robots[k]
            known = r.state.sim_time if r.state is not None else math.nan
            seq = r.send(t)
            recent = self._recent[k]
            recent[seq] = [[float(v) for v in t], time.perf_counter(), known, True]
            if len(recent) > RECENT:
                del recent[min(recent)]
            seqs.append(seq)
        return seqs

    def receive(self, fd=None):
        if fd is not None:
            return self._robots[self._by_fd[fd]].receive()
        got = False
        for r in self._robots:
            got = r.receive() or got
        return got

    def take(self):
        out = []
        for k, r in enumerate(self._robots):
            state = r.poll()
            if state is None:
                continue
            lag, joint = None, 0
            sent = self._recent[k].get(state.command_seq)
            if sent is not None:
                errors = [abs(a - b) for a, b in zip(state.positions, sent[0])]
                lag = max(errors)
                joint = errors.index(lag)
            out.append((k, state.mode, state.clamped, lag, joint))
        return out

    def state(self, robot):
        return self._robots[robot].state

    def seq(self, robot):
        return self._robots[robot].seq

    def answered(self):
        streaming = [r for r in self._robots if r.streaming()]
        return all(r.answered() for r in streaming) if streaming else None

    def counters(self, robot):
        r = self._robots[robot]
        return {"sent": r.sent, "received": r.received, "bad": r.bad, "stale": r.stale, "send_errors": r.send_errors}

    def _time(self, k, state):
        sent = self._recent[k].get(state.command_seq)
        if sent is not None and sent[3]:
            self._timings.append((k, time.perf_counter() - sent[1], state.sim_time - sent[2]))
            sent[3] = False     # a command is timed once, by the first state that applied it

    def take_timings(self):
        out, self._timings = self._timings, []
        return out

    def close(self):
        for r in self._robots:
            r.close()
