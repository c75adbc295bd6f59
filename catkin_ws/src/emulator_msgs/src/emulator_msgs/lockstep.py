"""The client side of the emulator's free-mode lockstep (emulator_msgs/LockstepAck on /lockstep).

A controller paced by sim time calls `cycle_done()` at the end of each cycle (its commands sent):
in free mode the emulator then starts no frame at or after the controller's next cycle (now +
period, or `next_cycle`) until the next call, so the controller never falls behind a world that
runs as fast as it can.
`leave()` when it stops cycling (a path follower between trips). With /use_sim_time false (a
real plant) it publishes nothing: the controller runs unchanged.

A scene may thin /clock (`clock_rate`: a dozen rospy nodes woken at every frame cost more than
the frames); a lockstep client cycles faster than that, so its cycles take every frame's clock
from /emulator/clock: `LockstepClient(name, period, "/emulator/clock")` and `wait_cycle(t)`
between cycles (over UDP that waits for the emulator's due instead, and no clock is on the
path), or, for a node that reads rospy's time in its cycles, `<remap from="/clock"
to="/emulator/clock"/>` in its launch entry.

Sleep to the next cycle with `sleep_until(t)`, not rospy.sleep(t - now) or rospy.Rate: those
read the clock a second time and sleep for the difference from there, so a /clock that arrives
in between moves the wake-up past t, possibly past the frame the emulator stopped at for this
client: both would wait for each other (until the emulator drops the client).
"""
import re
import threading
import time
import warnings

import rospy
from rosgraph_msgs.msg import Clock
from rospy.impl import simtime

from emulator_msgs.msg import LockstepAck
from emulator_msgs.lockstep_udp import UdpLockstep, parse_endpoint


def ensure_sim_time(client):
    """rospy reads /use_sim_time once, when the node starts: one that started before the emulator
    set it keeps the wall clock for good, and its acks, stamped with it, would hold no frame back
    (a motion controller that did so was never waited for, and its robots' watchdogs tripped).
    Such a node is switched to /clock here, and told how to avoid it: set /use_sim_time in the
    launch file, which roslaunch does before it starts any node."""
    if not rospy.rostime.is_wallclock():
        return
    rospy.logwarn("%s: /use_sim_time was set after this node started, so rospy took the wall clock; it takes "
                  "/clock from now on (set /use_sim_time in the launch file: "
                  "<param name=\"/use_sim_time\" value=\"true\"/>)" % client)
    simtime.init_simtime()


class LockstepClient:
    def __init__(self, client, period, cycle_clock="/clock"):
        """cycle_clock: the clock topic the client's cycles run on under sim time (it needs every
        frame's; a scene may thin /clock)."""
        self.client = client
        self.period = float(period)
        self.cycle_clock = cycle_clock
        self._frame_clock = None    # a FrameClock on cycle_clock, made when wait_cycle first needs it
        self.active = False
        self.pub = None
        if rospy.get_param("/use_sim_time", False):
            ensure_sim_time(client)
            # published synchronously (no queue_size): a queued ack waits for rospy's writer
            # thread to get the interpreter, and the emulator waits for the ack
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # rospy's advice to give a queue_size
                self.pub = rospy.Publisher("/lockstep", LockstepAck, tcp_nodelay=True)
            clock_rate = rospy.get_param("/emulator/clock_rate", 0.0)
            if clock_rate and rospy.remap_name(cycle_clock) == "/clock" and 1.0 / clock_rate > self.period:
                rospy.logwarn("%s: the emulator publishes /clock at %g Hz of sim time only, and this client "
                              "cycles every %g s: give it /emulator/clock (every frame) as its cycle clock, "
                              "or remap /clock to it"
                              % (client, clock_rate, self.period))
        self.udp = None             # lockstep_udp.UdpLockstep once the emulator names its endpoint
        self._udp_decided = self.pub is None
        self._udp_looked = -1e9     # wall time of the last look at the parameters
        self._last_ack = None       # (next_cycle, now, wake) of the last cycle_done
        self._udp_failed = None     # the endpoint that said nothing, not tried again

    def _transport(self, look=False):
        """UDP when a free-mode emulator names its endpoint (looked up at most once a second
        until the emulator has said its mode, or now with `look`), /lockstep otherwise."""
        if self._udp_decided or (not look and time.monotonic() - self._udp_looked < 1.0):
            return self.udp
        self._udp_looked = time.monotonic()
        mode = rospy.get_param("/emulator/mode", "")
        if not mode:
            return None             # the emulator has not started yet: /lockstep meanwhile
        self._udp_decided = True
        endpoint = rospy.get_param("/emulator/lockstep_udp", "")
        if mode == "free" and endpoint and _NAME.fullmatch(self.client):
            try:
                address = parse_endpoint(endpoint)
                if address == self._udp_failed:
                    self._udp_decided = False   # said nothing before: not again, but look for a new one
                    return None
                self.udp = UdpLockstep(self.client, address)
                rospy.loginfo("%s: lockstep over UDP with the emulator at %s" % (self.client, endpoint))
            except (ValueError, OSError) as e:
                rospy.logwarn("%s: lockstep over UDP not used (%s): acks go on /lockstep" % (self.client, e))
        return self.udp

    def resolve(self):
        """Looks now which way the acks go (a client that has seen the emulator's clock calls this
        before its first cycle); the UdpLockstep, or None for /lockstep."""
        return self._transport(look=True)

    def _udp_reached(self):
        """False once the endpoint has said nothing for two seconds of wall time (since the first
        ack over UDP, or since it last spoke: it answers the first ack, tells the dues, and says
        it is there every half second). Its acks reach no one then (a
        loopback address seen from another host, an emulator gone): /lockstep from then on, until
        /emulator/lockstep_udp names another endpoint (a restarted emulator)."""
        if self.udp.silent_for() < 2.0:
            return True
        rospy.logwarn("%s: no word from the emulator's lockstep endpoint %s:%d in 2 s: acks go on /lockstep"
                      % ((self.client,) + self.udp.endpoint))
        self._udp_failed = self.udp.endpoint
        self.udp.close()
        self.udp = None
        self._udp_decided = False   # a new endpoint (a restarted emulator) is taken when named
        return False

    def cycle_done(self, next_cycle=None, now=None, wake=None):
        """The cycle at sim time `now` (default: the clock's) has run. The emulator starts no
        frame at or after `next_cycle` (default now + period) until the next call; over UDP it
        says when a frame reaches `wake` (default next_cycle; at most next_cycle)."""
        if self.pub is None:
            return
        t = rospy.get_time() if now is None else float(now)
        self._last_ack = (next_cycle, t, wake)
        period = self.period if next_cycle is None else max(next_cycle - t, 1e-4)
        udp = self._transport()
        if udp is not None:
            udp.take()              # dues this client does not wait for (it cycles on /clock)
            if self._udp_reached():
                wake_in = period if wake is None else min(max(wake - t, 1e-4), period)
                udp.ack(t, period, wake_in)
                self.active = True
                return
        if not self.active:
            self._wait_for_the_emulator()
        self.active = True
        done = rospy.get_rostime() if now is None else rospy.Time.from_sec(t)
        self.pub.publish(LockstepAck(client=self.client, done=done, period=period))

    def wait_due(self, timeout):
        """Over UDP: waits up to `timeout` s of wall time for the emulator to say this client's
        next cycle is due; that frame's sim time, or None (also when the acks go on /lockstep,
        whose clients cycle on /clock). With none in `timeout`, the last ack goes again (a due
        lost, or the emulator dropped this client; two seconds without any answer and the acks
        go on /lockstep from then on)."""
        udp = self.udp
        if udp is None:
            return None
        t = udp.wait(timeout)
        if t is None and self._last_ack is not None:
            self.cycle_done(*self._last_ack)
        return t

    def wait_cycle(self, t, timeout=1.0):
        """Waits for the cycle at sim time `t` (after cycle_done said it comes next): over UDP for
        the emulator's due, otherwise on the cycle clock. The sim time of the frame it is due at
        (at t, or past it by less than a frame; sooner if the clock went back, a restarted
        emulator), or None at shutdown. A client that cycles this way takes no /clock on its
        path, so it need not remap rospy's (which a scene may thin) to every frame's."""
        while not rospy.is_shutdown():
            if self.udp is None:
                if self.pub is None:  # not on sim time (a real plant): the wall clock
                    sleep_until(t)
                    return None if rospy.is_shutdown() else rospy.get_time()
                if self.cycle_clock == "/clock":
                    return wait_for_clock(rospy.rostime.get_rostime_cond(), rospy.get_time, t)
                if self._frame_clock is None:
                    self._frame_clock = FrameClock(self.cycle_clock)
                return self._frame_clock.sleep_until(t)
            now = self.wait_due(timeout)
            if now is not None and (due(t, now) or now < t - 1.0):
                return now
        return None

    def _wait_for_the_emulator(self, timeout=5.0):
        """Joining: a free-mode emulator hears the acks only once it has connected to this
        publisher, which it does some time after the publisher appears. Acks sent before then
        are lost, and meanwhile the world runs on as fast as it can, unwaited for (a path
        follower's trip timed out in sim time within a second of wall time that way). So the
        first cycle waits, on the wall clock, for the connection."""
        if self.pub.get_num_connections() > 0 or rospy.get_param("/emulator/mode", "") != "free":
            return
        end = time.monotonic() + timeout
        while self.pub.get_num_connections() == 0 and time.monotonic() < end and not rospy.is_shutdown():
            time.sleep(0.005)

    def leave(self):
        if self.pub is None or not self.active:
            return
        self.active = False
        if self.udp is not None:
            self.udp.leave()
        else:
            self.pub.publish(LockstepAck(client=self.client, leaving=True))


_NAME = re.compile(r"[!-~]{1,63}")  # what the endpoint takes as a client's name

_sim_time = None  # /use_sim_time, read once (a parameter read is a call to the master)

# A cycle at t is due once the clock is within this of t: cycle times are sums of float periods
# (26.62 + 0.04 = 26.660000000000004), the clock is whole nanoseconds (26.66), and the emulator
# stops at 26.66 for a client due then. Without it both would wait for each other.
DUE_EPS = 1e-6


def due(t, now=None):
    return (rospy.get_time() if now is None else now) >= t - DUE_EPS


def sleep_until(t):
    """Sleeps until ROS time t (seconds); returns at once if it has passed, or when the clock
    goes back (a restarted emulator) or the node shuts down."""
    global _sim_time
    if _sim_time is None:
        _sim_time = bool(rospy.get_param("/use_sim_time", False))
    if not _sim_time:
        rest = t - rospy.get_time()
        if rest > DUE_EPS:
            time.sleep(rest)
        return
    wait_for_clock(rospy.rostime.get_rostime_cond(), rospy.get_time, t)


def wait_for_clock(cond, now_of, t):
    """Waits on `cond` (notified at each tick of a clock whose time `now_of()` gives, None before
    its first) until that time reaches t or goes back (a restarted emulator); the time then, or
    None at shutdown."""
    with cond:
        start = now_of()
        while not rospy.is_shutdown():
            now = now_of()
            if now is not None and (due(t, now) or (start is not None and now < start)):
                return now
            cond.wait(0.1)
    return None


class FrameClock:
    """Every frame's sim time from a clock topic of the emulator's (/emulator/clock), beside
    rospy's own (/clock, which a scene may thin): for a client whose cycles need every frame
    while the rest of its node is content with rospy's time."""

    def __init__(self, topic):
        self.now = None
        self._cond = threading.Condition()
        self._sub = rospy.Subscriber(topic, Clock, self._on_clock, queue_size=1, tcp_nodelay=True)

    def _on_clock(self, msg):
        with self._cond:
            self.now = msg.clock.to_sec()
            self._cond.notify_all()

    def sleep_until(self, t):
        """The frame's sim time once the clock reaches t (or goes back), None at shutdown."""
        return wait_for_clock(self._cond, lambda: self.now, t)
