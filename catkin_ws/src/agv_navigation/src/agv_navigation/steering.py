"""Steering of the path follower, without ROS: what to command an AGV each control cycle, given
where its localizer says it is and the planned path. Poses are (x, y, yaw) in the floor frame;
commands are (vx, vy, wz) in the AGV frame, as /<agv>/cmd_vel takes them.

A trip (`trip(drive, ...)`) follows the path, then docks on its goal:
- omni: pure pursuit on position with the path's heading for yaw (vx, vy and wz at once), then a
  proportional dock on all three;
- differential (no vy): a Reeds-Shepp path is driven leg by leg (a leg ends at a cusp, where the
  AGV stops and changes between forward and reverse), each by pure pursuit on curvature
  (wz = v * curvature); the dock turns towards the goal point, drives onto it and turns on the spot.
"""
import math


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def yaw_of(q):
    """The yaw of a geometry_msgs quaternion (or anything with x, y, z, w)."""
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def clamp(v, m):
    return max(-m, min(m, v))


def to_frame(pose, x, y):
    """(x, y) in the frame of `pose`."""
    px, py, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = x - px, y - py
    return c * dx + s * dy, -s * dx + c * dy


def legs(path):
    """The path cut at its cusps: [(direction, points)], direction +1 forward, -1 reverse (the
    pose's heading against the way the path goes on); a cusp point ends one leg and starts the next."""
    if len(path) < 2:
        return [(1, list(path))]
    out = []
    points, direction = [path[0]], 0
    for a, b in zip(path, path[1:]):
        step = (b[0] - a[0]) * math.cos(a[2]) + (b[1] - a[1]) * math.sin(a[2])
        d = direction if abs(step) < 1e-9 else (1 if step > 0 else -1)
        if direction and d != direction:
            out.append((direction, points))
            points = [a]
        direction = d or direction
        points.append(b)
    out.append((direction or 1, points))
    return out


def nearest_ahead(points, progress, x, y):
    """The index of the path point nearest (x, y), searching forward from `progress`."""
    def dist(i):
        return math.hypot(points[i][0] - x, points[i][1] - y)

    while progress + 1 < len(points) and dist(progress + 1) <= dist(progress):
        progress += 1
    return progress


def lookahead_point(points, progress, x, y, lookahead):
    target = progress
    while target + 1 < len(points) and math.hypot(points[target][0] - x, points[target][1] - y) < lookahead:
        target += 1
    return target


def remaining(points, progress, x, y):
    """Distance left along `points` from (x, y), which is near points[progress]."""
    nxt = min(progress + 1, len(points) - 1)
    s = math.hypot(points[nxt][0] - x, points[nxt][1] - y)
    for a, b in zip(points[nxt:-1], points[nxt + 1:]):
        s += math.hypot(b[0] - a[0], b[1] - a[1])
    return s


class OmniTrip:
    """Pure pursuit on position, the path's heading for yaw; docking closes x, y and yaw at once."""

    def __init__(self, path, goal, speed, lookahead, max_wz=1.0):
        self.path, self.goal = path, goal
        self.speed, self.lookahead, self.max_wz = speed, lookahead, max_wz
        self.progress = 0
        self.docking = False

    def command(self, pose):
        x, y, yaw = pose
        goal = self.goal
        if not self.docking:
            self.progress = nearest_ahead(self.path, self.progress, x, y)
            self.docking = math.hypot(goal[0] - x, goal[1] - y) < 0.15
        if self.docking:
            ex, ey = to_frame(pose, goal[0], goal[1])
            return clamp(1.2 * ex, 0.2), clamp(1.2 * ey, 0.2), clamp(1.5 * wrap(goal[2] - yaw), 0.5)
        target = lookahead_point(self.path, self.progress, x, y, self.lookahead)
        tx, ty, tyaw = self.path[target]
        lx, ly = to_frame(pose, tx, ty)
        d = math.hypot(lx, ly) or 1e-9
        v = min(self.speed, 1.5 * math.hypot(goal[0] - x, goal[1] - y) + 0.1)
        return lx / d * v, ly / d * v, clamp(1.5 * wrap(tyaw - yaw), self.max_wz)


class DifferentialTrip:
    """Leg by leg. Each leg begins with a turn on the spot to its heading (the drive can, and after
    a cusp the AGV may have come to rest a little askew), then pure pursuit on curvature: the arc
    from the AGV, tangent to its heading, through the lookahead point, driven forward or in
    reverse. The speed is what the drive can follow: it can brake before the leg's end (a cusp or
    the goal, where it stops), its yaw rate v * curvature stays within max_wz, and it can ramp
    the yaw rate up to the curvature coming within the lookahead (v^2 |k| <= max_alpha *
    lookahead: a Reeds-Shepp path's curvature jumps where an arc meets a straight). Then the dock:
    turn towards the goal point (forward or in reverse, whichever needs less turning), drive onto
    it, turn on the spot to the goal's yaw; hysteresis keeps it from dithering between driving
    and turning (the point is reached at tolerance / 2 and left again only beyond the tolerance)."""

    def __init__(self, path, goal, speed, lookahead, tolerance, max_wz=1.0, max_accel=0.5, max_alpha=1.0):
        self.legs = legs(path)
        self.curvatures = [path_curvatures(points) for _, points in self.legs]
        self.goal = goal
        self.speed, self.lookahead, self.tolerance = speed, lookahead, tolerance
        self.max_wz, self.max_accel, self.max_alpha = max_wz, max_accel, max_alpha
        self.leg, self.progress = 0, 0
        self.aligned = False
        self.docking = False
        self.placed = False

    def command(self, pose):
        while not self.docking and self.aligned and self.leg_done(pose):
            self.leg, self.progress, self.aligned = self.leg + 1, 0, False
            self.docking = self.leg >= len(self.legs)
        if self.docking:
            return self.dock(pose)
        if not self.aligned:
            turn = self.turn_to(pose, self.legs[self.leg][1][0][2], 0.05)
            if turn is not None:
                return turn
            self.aligned = True
        return self.pursue(pose)

    def turn_to(self, pose, yaw, within):
        """A turn on the spot towards `yaw`, slow enough to stop on it; None when within `within`."""
        err = wrap(yaw - pose[2])
        if abs(err) < within:
            return None
        return 0.0, 0.0, math.copysign(min(self.max_wz, 1.5 * abs(err), math.sqrt(self.max_alpha * abs(err))), err)

    def leg_done(self, pose, reach=0.03):
        """Within `reach` of the leg's end, or past it: nearest its last point and beyond the line
        through it across the way of travel there."""
        direction, points = self.legs[self.leg]
        end = points[-1]
        if math.hypot(end[0] - pose[0], end[1] - pose[1]) < reach:
            return True
        self.progress = nearest_ahead(points, self.progress, pose[0], pose[1])
        if self.progress + 1 < len(points):
            return False
        beyond = (pose[0] - end[0]) * math.cos(end[2]) + (pose[1] - end[1]) * math.sin(end[2])
        return beyond * direction > 0

    def pursue(self, pose):
        direction, points = self.legs[self.leg]
        x, y, _ = pose
        self.progress = nearest_ahead(points, self.progress, x, y)
        target = lookahead_point(points, self.progress, x, y, self.lookahead)
        lx, ly = to_frame(pose, points[target][0], points[target][1])
        d2 = lx * lx + ly * ly
        curvature = 2 * ly / d2 if d2 > 1e-12 else 0.0
        to_end = remaining(points, self.progress, x, y)
        # the speed it can still brake from before the end (v^2 = 2 a s, with a margin), and a creep to arrive
        v = min(self.speed, math.sqrt(2 * 0.8 * self.max_accel * to_end) + 0.03)
        ahead = max(self.curvatures[self.leg][self.progress:target + 3] + [abs(curvature)])
        if ahead > 1e-9:
            v = min(v, self.max_wz / ahead, math.sqrt(self.max_alpha * self.lookahead / ahead))
        v *= direction
        return v, 0.0, clamp(v * curvature, self.max_wz)

    def dock(self, pose, max_v=0.2, turn_first=0.2):
        x, y, yaw = pose
        goal = self.goal
        rho = math.hypot(goal[0] - x, goal[1] - y)
        if self.placed and rho > self.tolerance:
            self.placed = False
        if not self.placed and rho < self.tolerance / 2:
            self.placed = True
        if self.placed:
            return self.turn_to(pose, goal[2], 0.0) or (0.0, 0.0, 0.0)
        bearing = wrap(math.atan2(goal[1] - y, goal[0] - x) - yaw)
        sign = 1.0
        if abs(bearing) > math.pi / 2:  # behind: back onto it
            bearing, sign = wrap(bearing - math.pi), -1.0
        if abs(bearing) > turn_first:
            return self.turn_to(pose, wrap(yaw + bearing), 0.0)
        return sign * clamp(1.2 * rho * math.cos(bearing), max_v), 0.0, clamp(2.0 * bearing, 0.5)


def path_curvatures(points):
    """|curvature| at each point of a leg (the change of heading to the next over the distance)."""
    out = []
    for a, b in zip(points, points[1:]):
        ds = math.hypot(b[0] - a[0], b[1] - a[1])
        out.append(abs(wrap(b[2] - a[2])) / ds if ds > 1e-9 else 0.0)
    return out + [out[-1] if out else 0.0]


def trip(drive, path, goal, speed, lookahead, tolerance, max_wz=1.0, max_accel=0.5, max_alpha=1.0):
    """The steering of one trip for an AGV of `drive` ('omni' or 'differential'): command(pose)
    each control cycle gives (vx, vy, wz); `docking` says it has reached the goal's neighbourhood."""
    if drive == "differential":
        return DifferentialTrip(path, goal, speed, lookahead, tolerance, max_wz, max_accel, max_alpha)
    if drive == "omni":
        return OmniTrip(path, goal, speed, lookahead, max_wz)
    raise ValueError("drive must be omni or differential, not %r" % (drive,))
