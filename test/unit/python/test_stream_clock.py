"""The control cycle locked to the robots' state stream (motion_control.stream_clock), against a
simulated robot in virtual time: frames on the robot's own clock (a period a little off the
controller's, some start jitter), each applying the commands that arrived before it began and
answering each with a state at its end, over a link with a delay.

Properties over seeded random robots and controllers (each failure names its seed): once locked,
every command reaches the frame right after the one whose answer started its cycle (it never
waits a whole frame), the controller cycles once a frame and never late, and the spacing of the
cycles stays within the clock's window. The same robots driven by a plain timer do wait whole
frames: the measure tells the two apart. And a robot that stops answering, or runs slower frames,
does not stall the cycles.
"""
import heapq
import random

import pytest

from motion_control.stream_clock import StreamClock

SEEDS = range(60)
P = 0.008  # the controller's period (125 Hz)


class Robot:
    """Frames at phase + k * frame_period (+ jitter); answers every command at the end of the
    frame that applied it, with that frame's number and the last sequence it applied."""

    def __init__(self, rng, frame_period, jitter, cost, delay, silent_after=None):
        self.period, self.jitter, self.cost, self.delay = frame_period, jitter, cost, delay
        self.silent_after = silent_after
        self.next_frame = rng.uniform(0, frame_period)
        self.rng = rng
        self.inbox = []       # (arrival, seq)
        self.applied = {}     # seq -> the number of the frame that applied it

    def run_frame(self, answers):
        start, k = self.next_frame, len(self.applied_frames)
        arrived = [s for (a, s) in self.inbox if a <= start]
        self.inbox = [(a, s) for (a, s) in self.inbox if a > start]
        self.applied_frames.append(start)
        for s in arrived:
            self.applied[s] = k
        if arrived and (self.silent_after is None or start < self.silent_after):
            for _ in arrived:
                heapq.heappush(answers, (start + self.cost + self.delay, k, max(arrived)))
        self.next_frame += self.period + self.rng.uniform(0, self.jitter)

    applied_frames = None


def simulate(seed, locked=True, frame_ratio=None, silent_after=None, periods=400, offset=0.0):
    """A controller (locked to the stream, or on a plain timer) against a robot. Returns the
    robot, the cycles' start times and, per command sent, the newest frame the controller had
    heard of when its cycle started."""
    rng = random.Random(seed)
    ratio = frame_ratio if frame_ratio is not None else 1 + rng.uniform(-0.02, 0.02)
    robot = Robot(rng, P * ratio, jitter=rng.uniform(0, 0.1 * P), cost=rng.uniform(0.02, 0.3) * P,
                  delay=rng.uniform(0.001, 0.05) * P, silent_after=silent_after)
    robot.applied_frames = []
    compute = rng.uniform(0.02, 0.3) * P   # the longest a cycle takes; each takes 60-100 % of it
    clock = StreamClock(P, offset)
    answers = []                    # heap of (arrival, frame, command seq)
    seq, state_cmd, heard = 0, None, -1
    t, busy_until, grid = 0.0, 0.0, 0.0
    starts, observed, sent = [], {}, {}  # seq -> the newest frame heard of when its cycle started
    end = periods * P
    while t < end:
        streaming = state_cmd is not None and seq - state_cmd <= 1
        answered = (state_cmd == seq) if streaming else None
        if t >= busy_until and (clock.ready(t, answered) if locked else t >= grid):
            took = compute * rng.uniform(0.6, 1.0)
            if locked:
                clock.started(t)
                clock.computed(took)
            else:
                grid += P
            starts.append(t)
            seq += 1
            busy_until = t + took           # the command goes out when the cycle has computed it
            observed[seq], sent[seq] = heard, busy_until
            robot.inbox.append((busy_until + robot.delay, seq))
            streaming = state_cmd is not None and seq - state_cmd <= 1
            answered = (state_cmd == seq) if streaming else None
        wake = (clock.start_at(t, answered) if locked else grid)
        events = [robot.next_frame, max(wake, busy_until)] + ([answers[0][0]] if answers else [])
        later = [e for e in events if e > t]
        t = min(later) if later else t + 1e-9
        while robot.next_frame <= t:
            robot.run_frame(answers)
        while answers and answers[0][0] <= t:
            _, k, s = heapq.heappop(answers)
            heard, state_cmd = max(heard, k), max(state_cmd or 0, s)
    robot.sent = sent
    return robot, starts, observed


def frames_waited(robot, observed, after):
    """Per command whose cycle started after `after`: the frames between the newest frame the
    cycle knew of and the one that applied the command, beyond the next one (0: the command
    made the very next frame; 1 or more: it waited a whole frame or more)."""
    return [robot.applied[s] - k - 1 for s, k in observed.items()
            if s in robot.applied and k >= 0 and robot.applied_frames[k] > after]


@pytest.mark.parametrize("offset", [0.0, 0.5])
@pytest.mark.parametrize("seed", SEEDS)
def test_locked_commands_make_the_next_frame_and_cycles_follow_the_frames(seed, offset):
    robot, starts, observed = simulate(seed, offset=offset)
    warm = 20 * P
    waited = frames_waited(robot, observed, warm)
    assert waited and max(waited) == 0, "seed %d: a command waited %d frames" % (seed, max(waited))
    # and with an offset it waits for that frame that much less
    starts_of = robot.applied_frames
    waits = [starts_of[robot.applied[s]] - t for s, t in robot.sent.items() if t > warm and s in robot.applied]
    bound = (1 - offset + 0.05) * robot.period + robot.jitter
    assert max(waits) <= bound, "seed %d: a command waited %.2f of a frame" % (seed, max(waits) / robot.period)
    steady = [s for s in starts if s > warm]
    frames = [f for f in robot.applied_frames if f > warm]
    assert abs(len(steady) - len(frames)) <= 2, "seed %d: %d cycles for %d frames" % (seed, len(steady), len(frames))
    gaps = [b - a for a, b in zip(steady, steady[1:])]
    assert min(gaps) >= (1 - StreamClock.EARLY) * P - 1e-12, "seed %d: cycles %.3g ms apart" % (seed, 1e3 * min(gaps))
    assert max(gaps) <= (1 + StreamClock.LATE) * P + 1e-12, "seed %d: cycles %.3g ms apart" % (seed, 1e3 * max(gaps))


def test_a_plain_timer_against_the_same_robots_waits_whole_frames():
    # the measure tells a locked cycle from one on its own timer: as the two clocks drift through
    # each other, a timer's cycle sometimes starts just after a frame began, before its answer
    # came, and its command waits a whole frame
    waited = [seed for seed in SEEDS if max(frames_waited(*simulate(seed, locked=False)[::2], 20 * P)) > 0]
    assert len(waited) >= len(SEEDS) // 2, "only seeds %s" % waited


@pytest.mark.parametrize("seed", range(20))
def test_a_robot_that_stops_answering_does_not_stall_the_cycles(seed):
    silent = 100 * P
    robot, starts, observed = simulate(seed, silent_after=silent)
    after = [s for s in starts if s > silent + 5 * P]
    gaps = [b - a for a, b in zip(after, after[1:])]
    # after two unanswered commands the robot is not waited for: the cycles keep their own period
    assert gaps and max(gaps) <= P + 1e-9 and min(gaps) >= P - 1e-9, "seed %d: gaps %s" % (seed, gaps[:5])


@pytest.mark.parametrize("seed", range(20))
def test_slower_frames_never_hold_a_cycle_past_the_window(seed):
    robot, starts, observed = simulate(seed, frame_ratio=2.5)
    gaps = [b - a for a, b in zip(starts, starts[1:])]
    assert max(gaps) <= (1 + StreamClock.LATE) * P + 1e-9, "seed %d: %.3g ms" % (seed, 1e3 * max(gaps))


def test_bad_periods_are_refused():
    for bad in (0, -1, float("nan")):
        with pytest.raises(ValueError, match="period"):
            StreamClock(bad)
    for bad in (-0.1, 0.9, float("nan")):
        with pytest.raises(ValueError, match="offset"):
            StreamClock(P, bad)
