"""Localizing an AGV from an external tracker and its own odometry, as a controller must when
the AGV has no localizer of its own (the AGV device's `localizer: false`). No ROS here: the
path follower feeds it messages' contents and publishes what it says.

The tracker's sightings are late (its latency) and noisy; odometry is smooth but drifts. So a
sighting stamped t corrects the odometry as it was at t: the correction (world -> odom, REP
105's map -> odom) is sighting * odom(t)^-1, blended into the last one by `gain` (1 takes each
sighting whole), and the estimate now is correction * odom(now).
"""
import bisect
import math


def compose(a, b):
    """a * b for planar poses (x, y, yaw): b expressed in a's frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap(a[2] + b[2]))


def inverse(a):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], wrap(-a[2]))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


class TrackerOdometry:
    """The AGV's pose from tracker sightings and odometry. `history` s of odometry are kept to
    meet sightings as late as that."""

    def __init__(self, gain=0.5, history=2.0):
        if not 0 < gain <= 1:
            raise ValueError("gain must be in (0, 1], not %r" % (gain,))
        self.gain = gain
        self.history = history
        self.stamps, self.odom = [], []
        self.correction = None  # world -> odom, once a sighting came

    def on_odometry(self, stamp, pose):
        """An odometry message (its stamp, x, y, yaw in the odom frame); the estimate now, or None
        before the first sighting."""
        if self.stamps and stamp < self.stamps[-1]:
            self.stamps, self.odom = [], []  # time went back: a reset of the emulator
        self.stamps.append(stamp)
        self.odom.append(tuple(pose))
        while self.stamps and self.stamps[0] < stamp - self.history:
            self.stamps.pop(0)
            self.odom.pop(0)
        return self.estimate()

    def on_sighting(self, stamp, pose):
        """A tracker's sighting (stamped when its picture was taken). False when no odometry is
        kept from that time (a sighting older than `history`, or before the first odometry)."""
        at = self.odometry_at(stamp)
        if at is None:
            return False
        seen = compose(tuple(pose), inverse(at))
        if self.correction is None:
            self.correction = seen
        else:  # blended on the angle's circle, so that a correction near +-pi does not flip
            g, c = self.gain, self.correction
            yaw = math.atan2((1 - g) * math.sin(c[2]) + g * math.sin(seen[2]),
                             (1 - g) * math.cos(c[2]) + g * math.cos(seen[2]))
            self.correction = ((1 - g) * c[0] + g * seen[0], (1 - g) * c[1] + g * seen[1], yaw)
        return True

    def odometry_at(self, stamp):
        """Odometry at `stamp`, interpolated between the messages around it."""
        if not self.stamps or stamp < self.stamps[0] - 1e-9 or stamp > self.stamps[-1] + 0.5:
            return None
        i = bisect.bisect_left(self.stamps, stamp)
        if i >= len(self.stamps):
            return self.odom[-1]
        if i == 0 or self.stamps[i] == stamp:
            return self.odom[i]
        t0, t1 = self.stamps[i - 1], self.stamps[i]
        f = (stamp - t0) / (t1 - t0)
        a, b = self.odom[i - 1], self.odom[i]
        return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), wrap(a[2] + f * wrap(b[2] - a[2])))

    def estimate(self):
        if self.correction is None or not self.odom:
            return None
        return compose(self.correction, self.odom[-1])
