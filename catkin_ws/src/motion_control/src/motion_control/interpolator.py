"""Time-parameterised motions: the pose (or joint values) a move should have at time t.

A move is a path parameter u in [0, 1] driven by a trapezoidal speed profile (accelerate,
cruise, brake; a triangle when the move is too short to reach the speed), and a path that
maps u to a pose. Both are known in closed form, so the controller asks "where at t?" each
cycle and never integrates speeds (no drift, and a late cycle just lands further along).
"""
import math

import numpy as np

from . import _kinematics_core as _core


class Trapezoid:
    """s(t) from 0 to `length` with |s'| <= vmax, |s''| <= amax, at rest at both ends."""

    def __init__(self, length, vmax, amax):
        if length < 0 or vmax <= 0 or amax <= 0:
            raise ValueError("trapezoid needs length >= 0 and positive speed and acceleration")
        self.length, self.amax = float(length), float(amax)
        # the speed it actually reaches: vmax, or less when it must brake before getting there
        self.vpeak = min(float(vmax), math.sqrt(self.length * self.amax))
        self.t_acc = self.vpeak / self.amax if self.vpeak > 0 else 0.0
        d_acc = 0.5 * self.amax * self.t_acc ** 2
        self.t_cruise = (self.length - 2 * d_acc) / self.vpeak if self.vpeak > 0 else 0.0
        self.duration = 2 * self.t_acc + self.t_cruise
        self._d_acc = d_acc

    def at(self, t):
        """(s, s') at time t (clamped to [0, duration])."""
        if t <= 0 or self.duration == 0:
            return 0.0, 0.0
        if t >= self.duration:
            return self.length, 0.0
        a, ta = self.amax, self.t_acc
        if t < ta:
            return 0.5 * a * t * t, a * t
        if t < ta + self.t_cruise:
            return self._d_acc + self.vpeak * (t - ta), self.vpeak
        left = self.duration - t
        return self.length - 0.5 * a * left * left, a * left


class Braking:
    """A profile cut short at `t_stop`: from there it brakes at the profile's acceleration limit.

    Used when a goal is cancelled: the arm leaves the path where it is, smoothly, instead of
    being told to stop dead (which its controller could not follow)."""

    def __init__(self, profile, t_stop):
        self.amax = profile.amax
        self.s0, self.v0 = profile.at(t_stop)
        self.t_stop = t_stop
        self.duration = t_stop + self.v0 / self.amax
        self.length = self.s0 + self.v0 ** 2 / (2 * self.amax)
        self._profile = profile

    def at(self, t):
        if t <= self.t_stop:
            return self._profile.at(t)
        dt = min(t, self.duration) - self.t_stop
        return self.s0 + self.v0 * dt - 0.5 * self.amax * dt * dt, max(self.v0 - self.amax * dt, 0.0)


# --- rotations as unit quaternions (x, y, z, w), batched over the first axis -----------------

def matrix_to_quaternion(r):
    """(R, 4) unit quaternions (x, y, z, w) of rotation matrices (R, 3, 3)."""
    r = np.asarray(r).reshape(-1, 3, 3)
    q = np.empty((r.shape[0], 4))
    for i, m in enumerate(r):
        tr = m[0, 0] + m[1, 1] + m[2, 2]
        if tr > 0:                      # the largest component first keeps the division well-conditioned
            s = 2 * math.sqrt(tr + 1)
            q[i] = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
        else:
            k = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
            a, b = (k + 1) % 3, (k + 2) % 3
            s = 2 * math.sqrt(1 + m[k, k] - m[a, a] - m[b, b])
            q[i, k] = s / 4
            q[i, a] = (m[a, k] + m[k, a]) / s
            q[i, b] = (m[b, k] + m[k, b]) / s
            q[i, 3] = (m[b, a] - m[a, b]) / s
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def quaternion_to_matrix(q):
    """(R, 3, 3) rotation matrices of quaternions (R, 4) (x, y, z, w); normalised first."""
    q = np.asarray(q, dtype=float).reshape(-1, 4)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1)], axis=1)


# A half turn is as near either way round, and its quaternions' dot is a rounding's width from 0,
# of a sign that differs between numpy's sum and the compiled core's: within this, both keep q1
# (kinematics_core/pose.cpp, kHalfTurnDot), so both turn the same way.
HALF_TURN_DOT = 1e-12


def slerp(q0, q1, u):
    """Spherical interpolation of unit quaternions (R, 4) at fractions u (R,), the short way round."""
    q0, q1, u = np.atleast_2d(q0), np.atleast_2d(q1).copy(), np.atleast_1d(u)
    dot = np.sum(q0 * q1, axis=1)
    q1[dot < -HALF_TURN_DOT] *= -1      # q and -q are the same rotation: take the nearer one
    dot = np.clip(np.abs(dot), -1.0, 1.0)
    theta = np.arccos(dot)
    s = np.sin(theta)
    near = s < 1e-9                     # same orientation: the weights' limit is linear
    w0 = np.where(near, 1 - u, np.sin((1 - u) * theta) / np.where(near, 1, s))
    w1 = np.where(near, u, np.sin(u * theta) / np.where(near, 1, s))
    q = w0[:, None] * q0 + w1[:, None] * q1
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def quaternion_angle(q0, q1):
    dot = abs(float(np.dot(np.ravel(q0), np.ravel(q1))))
    return 2 * math.acos(min(1.0, dot))


class LinearMove:
    """The tool in a straight line from `start` to `end` (4x4 poses), its orientation slerped.

    One profile drives position and orientation together, scaled so that neither the linear
    speed/acceleration nor the angular speed/acceleration exceeds its limit: both arrive at
    the same instant, and a pure re-orientation (no travel) works too.
    """
    kind = "linear"

    def __init__(self, start, end, speed, accel, angular_speed, angular_accel):
        self.start, self.end = np.array(start, dtype=float), np.array(end, dtype=float)
        self.p0, self.p1 = self.start[:3, 3], self.end[:3, 3]
        self.q0, self.q1 = matrix_to_quaternion(self.start[:3, :3])[0], matrix_to_quaternion(self.end[:3, :3])[0]
        self.distance = float(np.linalg.norm(self.p1 - self.p0))
        self.angle = quaternion_angle(self.q0, self.q1)
        # u' <= v / L and u' <= w / theta; likewise for the acceleration
        vmax = min(speed / self.distance if self.distance > 0 else math.inf,
                   angular_speed / self.angle if self.angle > 0 else math.inf)
        amax = min(accel / self.distance if self.distance > 0 else math.inf,
                   angular_accel / self.angle if self.angle > 0 else math.inf)
        if math.isinf(vmax):            # start == end: a move of no length and no time
            vmax, amax = 1.0, 1.0
        self.profile = Trapezoid(1.0 if self.distance > 0 or self.angle > 0 else 0.0, vmax, amax)

    @property
    def duration(self):
        return self.profile.duration

    def fraction(self, t):
        return self.profile.at(t)[0]

    def pose(self, t):
        return linear_poses([self], [t])[0]

    def brake(self, t):
        self.profile = Braking(self.profile, t)


def line_ends(moves):
    """The ends of linear moves stacked for line_poses_at: (p0, p1, q0, q1), (R, 3) and (R, 4)."""
    return (np.array([m.p0 for m in moves]), np.array([m.p1 for m in moves]),
            np.array([m.q0 for m in moves]), np.array([m.q1 for m in moves]))


def line_poses_at(ends, u, compiled=True):
    """The poses (R, 4, 4) of the lines with these ends (line_ends) at path fractions u (R,):
    one slerp for all (compiled by default; `compiled=False` runs the numpy reference)."""
    p0, p1, q0, q1 = ends
    u = np.asarray(u, dtype=float)
    if compiled:
        return _core.line_poses(p0, p1, q0, q1, u)
    out = np.zeros((len(u), 4, 4))
    out[:, :3, :3] = quaternion_to_matrix(slerp(q0, q1, u))
    out[:, :3, 3] = p0 + u[:, None] * (p1 - p0)
    out[:, 3, 3] = 1.0
    return out


def linear_poses(moves, times, compiled=True):
    """The poses (R, 4, 4) of several linear moves at their own times."""
    return line_poses_at(line_ends(moves), [m.fraction(t) for m, t in zip(moves, times)], compiled)


class JointMove:
    """All joints from `start` to `end` along a synchronised trapezoid: one profile in u for all,
    scaled to the slowest joint, so they leave and arrive together and none exceeds its
    speed (`speed`, per joint or one for all) or acceleration limit."""
    kind = "joint"

    def __init__(self, start, end, speed, accel):
        self.start, self.end = np.array(start, dtype=float), np.array(end, dtype=float)
        delta = np.abs(self.end - self.start)
        speed = np.broadcast_to(np.asarray(speed, dtype=float), delta.shape)
        accel = np.broadcast_to(np.asarray(accel, dtype=float), delta.shape)
        moving = delta > 0
        if moving.any():
            vmax = float(np.min(speed[moving] / delta[moving]))
            amax = float(np.min(accel[moving] / delta[moving]))
            self.profile = Trapezoid(1.0, vmax, amax)
        else:
            self.profile = Trapezoid(0.0, 1.0, 1.0)

    @property
    def duration(self):
        return self.profile.duration

    def fraction(self, t):
        return self.profile.at(t)[0]

    def joints(self, t):
        return self.start + self.fraction(t) * (self.end - self.start)

    def brake(self, t):
        self.profile = Braking(self.profile, t)
