"""Localizing an AGV from a late, noisy tracker and drifting odometry (agv_navigation.localization),
as a property over seeded drives: whatever the drift, the noise and the latency, the estimate
stays near the truth while odometry alone wanders off; sightings older than the odometry kept
are refused; a reset (time going back) starts afresh."""
import math
import random

import pytest

from agv_navigation.localization import TrackerOdometry, compose, inverse, wrap


def drive(seed, seconds=60.0, dt=0.05):
    """A seeded AGV on a wavy course: true poses, and odometry with a scale error and a yaw bias."""
    rnd = random.Random(seed)
    scale, bias = 1 + rnd.uniform(-0.03, 0.03), rnd.uniform(-0.01, 0.01)
    v, w0 = rnd.uniform(0.2, 0.8), rnd.uniform(-0.5, 0.5)
    truth, odom = [(0.0, 0.0, 0.0)], [(0.0, 0.0, 0.0)]
    for k in range(int(seconds / dt)):
        w = w0 + 0.4 * math.sin(0.3 * k * dt)
        x, y, yaw = truth[-1]
        truth.append((x + v * math.cos(yaw) * dt, y + v * math.sin(yaw) * dt, wrap(yaw + w * dt)))
        ox, oy, oyaw = odom[-1]
        odom.append((ox + scale * v * math.cos(oyaw) * dt, oy + scale * v * math.sin(oyaw) * dt,
                     wrap(oyaw + (w + bias) * dt)))
    return truth, odom, dt, rnd


@pytest.mark.parametrize("seed", range(20))
def test_the_estimate_follows_the_truth_where_odometry_drifts(seed):
    truth, odom, dt, rnd = drive(seed)
    latency, sigma = rnd.choice([0.0, 0.1, 0.25]), rnd.choice([0.002, 0.01])
    loc = TrackerOdometry(gain=rnd.choice([0.3, 0.6, 1.0]))
    pending, worst, drift = [], 0.0, 0.0
    for k, (t_pose, o_pose) in enumerate(zip(truth, odom)):
        t = k * dt
        if k % 2 == 0:  # a picture at 10 Hz, out `latency` later
            pending.append((t + latency, t, (t_pose[0] + rnd.gauss(0, sigma), t_pose[1] + rnd.gauss(0, sigma),
                                             wrap(t_pose[2] + rnd.gauss(0, sigma)))))
        loc.on_odometry(t, o_pose)
        while pending and pending[0][0] <= t + 1e-9:
            _, taken, seen = pending.pop(0)
            assert loc.on_sighting(taken, seen)
        est = loc.estimate()
        if t > 2.0:
            worst = max(worst, math.hypot(est[0] - t_pose[0], est[1] - t_pose[1]))
            drift = max(drift, math.hypot(o_pose[0] - t_pose[0], o_pose[1] - t_pose[1]))
    assert worst < 0.01 + 5 * sigma, "seed %d: %.3f m off (odometry alone %.3f m)" % (seed, worst, drift)
    assert drift > 3 * worst or drift < 0.05, "seed %d: the drive should make odometry drift" % seed


def test_stale_and_early_sightings_are_refused_and_a_reset_starts_afresh():
    loc = TrackerOdometry(history=1.0)
    assert not loc.on_sighting(0.0, (1, 1, 0))  # no odometry yet
    for k in range(40):
        loc.on_odometry(k * 0.05, (k * 0.05, 0, 0))
    assert not loc.on_sighting(0.5, (0, 0, 0))  # older than the second of odometry kept
    assert loc.on_sighting(1.5, (1.5, 2.0, 0))   # at the odometry of 1.5 s: world is odom + 2 m in y
    x, y, _ = loc.estimate()
    assert abs(x - 1.95) < 1e-9 and abs(y - 2.0) < 1e-9
    loc.on_odometry(0.0, (0, 0, 0))  # time went back
    assert loc.odometry_at(1.5) is None


def test_compose_and_inverse_undo_each_other():
    rnd = random.Random(3)
    for _ in range(100):
        a = (rnd.uniform(-5, 5), rnd.uniform(-5, 5), rnd.uniform(-math.pi, math.pi))
        b = (rnd.uniform(-5, 5), rnd.uniform(-5, 5), rnd.uniform(-math.pi, math.pi))
        back = compose(inverse(a), compose(a, b))
        assert all(abs(u - v) < 1e-9 for u, v in zip(back[:2], b[:2])) and abs(wrap(back[2] - b[2])) < 1e-9
    with pytest.raises(ValueError):
        TrackerOdometry(gain=0)
