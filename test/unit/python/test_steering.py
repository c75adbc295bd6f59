"""agv_navigation.steering, the path follower's steering without ROS: paths cut at their cusps,
and, as a property over seeded random Reeds-Shepp-like paths (arcs of radius >= 0.5 m and
straights, forward and in reverse, 1 to 4 legs) and start errors, a trip driven on a model of
the AGV's drive (the device's speed clamp and acceleration ramp, exact arcs) stays near its
path and docks within tolerance, for both kinds of drive."""
import math
import os
import random

import pytest

from agv_navigation.steering import legs, trip, wrap

CASES = 40
FIRST_SEED = int(os.environ.get("PROPERTY_SEED", "1"))  # PROPERTY_SEED=<failing seed> runs that case first
CONTROL_HZ, DRIVE_HZ = 20, 100
MAX_SPEED = (1.0, 0.5, 1.0)   # vx, vy, wz, as the scenes' AGVs
MAX_ACCEL = (0.5, 0.5, 1.0)
TOLERANCE, YAW_TOLERANCE = 0.01, 0.01
MARGIN = 0.15  # the clearance the navigation rostests plan with (planner ~margin): pure pursuit cuts arcs


def sample_path(pieces, start=(0.0, 0.0, 0.0), spacing=0.05):
    """Poses every `spacing` m along (curvature, length, direction) pieces, as the planner's
    nav_msgs/Path gives them (the yaw is the AGV's heading, also when it backs)."""
    x, y, yaw = start
    path = [(x, y, yaw)]
    for k, length, direction in pieces:
        n = max(1, int(round(length / spacing)))
        ds = direction * length / n
        for _ in range(n):
            dth = k * ds
            if abs(dth) > 1e-12:
                x += (math.sin(yaw + dth) - math.sin(yaw)) / k
                y += (math.cos(yaw) - math.cos(yaw + dth)) / k
            else:
                x += ds * math.cos(yaw)
                y += ds * math.sin(yaw)
            yaw = wrap(yaw + dth)
            path.append((x, y, yaw))
    return path


class DriveModel:
    """The AGV device's drive (plugins/agv/drive.cpp): clamp, ramp within max_accel, exact arcs."""

    def __init__(self, pose, differential):
        self.x, self.y, self.yaw = pose
        self.differential = differential
        self.now = [0.0, 0.0, 0.0]
        self.target = [0.0, 0.0, 0.0]

    def command(self, vx, vy, wz):
        t = [vx, 0.0 if self.differential else vy, wz]
        self.target = [max(-m, min(m, v)) for v, m in zip(t, MAX_SPEED)]

    def step(self, dt):
        self.now = [n + max(-a * dt, min(a * dt, t - n)) for n, t, a in zip(self.now, self.target, MAX_ACCEL)]
        vx, vy, wz = self.now
        dth, dx, dy = wz * dt, vx * dt, vy * dt
        if abs(dth) > 1e-9:
            k1, k2 = math.sin(dth) / dth, (1 - math.cos(dth)) / dth
            dx, dy = k1 * dx - k2 * dy, k2 * dx + k1 * dy
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        self.x += c * dx - s * dy
        self.y += s * dx + c * dy
        self.yaw = wrap(self.yaw + dth)

    @property
    def pose(self):
        return (self.x, self.y, self.yaw)


def drive_trip(drive, path, start, max_s=120.0):
    """Steers the model along `path` as path_follower.py does: a command each control cycle, done
    when within tolerance for half a second. Returns (docked, largest distance off the path)."""
    goal = path[-1]
    steer = trip(drive, path, goal, speed=0.6, lookahead=0.3, tolerance=TOLERANCE)
    model = DriveModel(start, drive == "differential")
    off, settled = 0.0, 0
    for _ in range(int(max_s * CONTROL_HZ)):
        pose = model.pose
        off = max(off, min(math.hypot(p[0] - pose[0], p[1] - pose[1]) for p in path))
        ex, ey, eyaw = goal[0] - pose[0], goal[1] - pose[1], wrap(goal[2] - pose[2])
        if math.hypot(ex, ey) < TOLERANCE and abs(eyaw) < YAW_TOLERANCE:
            model.command(0, 0, 0)
            settled += 1
            if settled > CONTROL_HZ * 0.5:
                return True, off
        else:
            settled = 0
            model.command(*steer.command(pose))
        for _ in range(DRIVE_HZ // CONTROL_HZ):
            model.step(1.0 / DRIVE_HZ)
    return False, off


def random_pieces(rng):
    pieces, direction = [], 1
    for _ in range(rng.randint(1, 4)):  # legs
        for _ in range(rng.randint(1, 3)):  # arcs and straights within a leg
            k = rng.choice([0.0, rng.uniform(-2.0, 2.0)])
            pieces.append((k, rng.uniform(0.3, 2.0), direction))
        direction = -direction
    return pieces


def test_legs_cut_at_cusps():
    path = sample_path([(0.0, 1.0, 1), (1.0, 0.5, 1), (0.0, 1.0, -1), (-2.0, 0.4, 1)])
    cut = legs(path)
    assert [d for d, _ in cut] == [1, -1, 1]
    assert sum(len(p) for _, p in cut) == len(path) + 2  # each cusp point ends one leg and starts the next
    assert cut[0][1][-1] == cut[1][1][0]
    assert legs(sample_path([(0.0, 2.0, -1)]))[0][0] == -1
    assert len(legs(path[:1])) == 1


def test_an_unknown_drive_is_refused():
    with pytest.raises(ValueError, match="omni or differential"):
        trip("tracked", [(0, 0, 0), (1, 0, 0)], (1, 0, 0), 0.6, 0.3, 0.01)


@pytest.mark.parametrize("drive", ["differential", "omni"])
def test_property_a_trip_stays_near_its_path_and_docks(drive):
    for seed in range(FIRST_SEED, FIRST_SEED + CASES):
        rng = random.Random(seed)
        pieces = random_pieces(rng)
        if drive == "omni":
            pieces = [(k, length, 1) for k, length, _ in pieces]  # the SE(2) planner's paths go forward
        path = sample_path(pieces)
        # the localizer's start is off the path's first pose by up to 2 cm and 0.05 rad
        start = (rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), rng.uniform(-0.05, 0.05))
        docked, off = drive_trip(drive, path, start)
        what = "seed %d (%s, pieces %s)" % (seed, drive, [(round(k, 2), round(s, 2), d) for k, s, d in pieces])
        assert docked, "did not dock: " + what
        assert off < MARGIN, "%.3f m off the path: %s" % (off, what)
