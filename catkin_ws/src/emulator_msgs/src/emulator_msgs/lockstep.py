"""The client side of the emulator's free-mode lockstep (emulator_msgs/LockstepAck on /lockstep).

A controller paced by sim time calls `cycle_done()` at the end of each cycle (its commands sent):
in free mode the emulator then starts no frame at or after the controller's next cycle (now +
period, or `next_cycle`) until the next call, so the controller never falls behind a world that
runs as fast as it can.
`leave()` when it stops cycling (a path follower between trips). With /use_sim_time false (a
real plant) it publishes nothing: the controller runs unchanged.

A scene may thin /clock (`clock_rate`: a dozen rospy nodes woken at every frame cost more than
the frames); a lockstep client cycles faster than that, so it takes every frame's clock from
/emulator/clock: `<remap from="/clock" to="/emulator/clock"/>` in its launch entry.

Sleep to the next cycle with `sleep_until(t)`, not rospy.sleep(t - now) or rospy.Rate: those
read the clock a second time and sleep for the difference from there, so a /clock that arrives
in between moves the wake-up past t, possibly past the frame the emulator stopped at for this
client: both would wait for each other (until the emulator drops the client).
"""
import time
import warnings

import rospy
from rospy.impl import simtime

from emulator_msgs.msg import LockstepAck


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
    def __init__(self, client, period):
        self.client = client
        self.period = float(period)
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
            if clock_rate and rospy.remap_name("/clock") == "/clock" and 1.0 / clock_rate > self.period:
                rospy.logwarn("%s: the emulator publishes /clock at %g Hz of sim time only, and this client "
                              "cycles every %g s: remap /clock to /emulator/clock (every frame)"
                              % (client, clock_rate, self.period))

    def cycle_done(self, next_cycle=None):
        if self.pub is None:
            return
        if not self.active:
            self._wait_for_the_emulator()
        self.active = True
        now = rospy.get_rostime()
        period = self.period if next_cycle is None else max(next_cycle - now.to_sec(), 1e-4)
        self.pub.publish(LockstepAck(client=self.client, done=now, period=period))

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
        self.pub.publish(LockstepAck(client=self.client, leaving=True))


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
    cond = rospy.rostime.get_rostime_cond()
    start = rospy.get_time()
    with cond:
        while not rospy.is_shutdown():
            now = rospy.get_time()
            if due(t, now) or now < start:
                return
            cond.wait(0.1)
