"""The control cycle on the wall clock, locked to the robots' state stream.

A robot answers each command with a state sent at the end of the frame that applied it
(plugins/robot/README.md). A controller whose timer runs by itself beats slowly against the
robots' frames: when its cycle falls just before a frame ends, its commands arrive after the
next frame has begun and wait that whole frame (one arm in the remote-robots benchmark:
command-to-motion latency p50 0.24 ms but p99 8.1 ms in one run, as the two clocks drifted
through each other). Drivers of real arms are clocked by the arm's stream instead (a UR driver's
read waits for the next RTDE package). So here: the cycle due at t starts once every robot
has answered the last command sent to it (its commands going out `offset` of a period after
the answers came, between t - EARLY * period and t + LATE * period), and at
t + LATE * period in any case (a silent robot, a real one switched off, must not hold the
others; a robot that missed two answers is not waited for until it answers again, and with no
robot answering the cycles keep their own time). The next cycle is due one period after this
one started: the timer follows the stream, and once locked the commands of every cycle go out
just after the robots' last frame ended (or `offset` later), in time for their next.
"""
import collections
import select
import time


class StreamClock:
    EARLY = 0.25   # of a period: the earliest a cycle starts before it is due (robots with faster frames)
    LATE = 0.5     # of a period: the longest a cycle waits past its due time for the robots' answers
    RECENT = 32    # cycles whose compute time the estimate of the next one takes the longest of

    def __init__(self, period, offset=0.0):
        """offset: of a period after the answers came, when the cycle's commands go out. 0 (at
        once) leaves the most room before the robots' next frame, for a cycle delayed by the
        scheduler; 0.5 halves the time the commands then wait for that frame."""
        if not period > 0:
            raise ValueError("period must be positive, got %r" % (period,))
        if not 0 <= offset <= 1 - self.EARLY:
            raise ValueError("offset must be within [0, %g] of a period, got %r" % (1 - self.EARLY, offset))
        self.period, self.offset = float(period), float(offset)
        self.due = None         # the first cycle starts at once
        self.answered_at = None  # when this cycle's answers were all in
        self.computes = collections.deque(maxlen=self.RECENT)

    def computed(self, seconds):
        """How long the last cycle took to compute its commands."""
        self.computes.append(float(seconds))

    def start_at(self, now, answered):
        """When the cycle starts, given whether every robot that answers has answered the last
        command (None: no robot answers, and the cycle keeps its own time). The answers in, the
        commands go out `offset` of a period later (a cycle that takes longer starts at once)."""
        if self.due is None:
            return now
        if answered is None:
            return self.due
        if not answered:
            return self.due + self.LATE * self.period
        if self.answered_at is None:
            self.answered_at = now
        compute = max(self.computes) if self.computes else 0.0
        at = self.answered_at + max(0.0, self.offset * self.period - compute)
        return min(max(at, self.due - self.EARLY * self.period), self.due + self.LATE * self.period)

    def ready(self, now, answered):
        """Whether the cycle starts at `now`."""
        return now >= self.start_at(now, answered)

    def started(self, now):
        """A cycle starts at `now`: (late, skipped), late when it starts more than a period after
        it was due, skipped the whole periods it missed. The next is due a period from now."""
        behind = 0.0 if self.due is None else now - self.due
        late = behind > self.period
        self.due = now + self.period
        self.answered_at = None
        return late, int(behind / self.period) if late else 0


def run_on_stream(controller, period, on_cycle, keep_going, now=time.monotonic, offset=0.0, sends_first=False):
    """Calls on_cycle(now, late, skipped) for every cycle, locked to the state stream of the
    controller's robots (a JointDataController: fds(), receive(fd), answered()), until
    keep_going() is false. Waits in epoll between cycles, woken by the states as they come.
    sends_first: on_cycle sends its commands as it starts, computed a cycle ahead (the offset
    then needs no room for the computing)."""
    clock = StreamClock(period, offset)
    poller = select.epoll()
    for fd in controller.fds():
        poller.register(fd, select.EPOLLIN)
    try:
        while keep_going():
            t = now()
            answered = controller.answered()
            start = clock.start_at(t, answered)
            if t >= start:
                late, skipped = clock.started(t)
                on_cycle(t, late, skipped)
                clock.computed(0.0 if sends_first else now() - t)
                continue
            wait = start - t
            if wait <= 0:
                continue
            for fd, _ in poller.poll(wait):
                controller.receive(fd)
    finally:
        poller.close()
