"""motion_control.interpolator: trapezoids, straight lines with slerped orientation, and
synchronised joint moves, sampled finely and checked against their limits."""
import math

import numpy as np
import pytest

from motion_control.interpolator import (JointMove, LinearMove, Trapezoid, matrix_to_quaternion,
                                         quaternion_to_matrix, slerp)
from motion_control.kinematics import rotation_log, rpy_matrix

DT = 1e-3


def pose(xyz, rpy):
    t = np.eye(4)
    t[:3, :3] = rpy_matrix(*rpy)
    t[:3, 3] = xyz
    return t


def sample(fn, duration):
    ts = np.arange(0.0, duration + 5 * DT, DT)
    return ts, np.array([fn(t) for t in ts])


@pytest.mark.parametrize("length,vmax,amax", [(1.0, 0.5, 2.0), (0.01, 0.5, 2.0), (0.0, 1.0, 1.0)])
def test_trapezoid_limits_and_ends(length, vmax, amax):
    p = Trapezoid(length, vmax, amax)
    ts, sv = sample(p.at, p.duration)
    s, v = sv[:, 0], sv[:, 1]
    assert s[0] == 0 and v[0] == 0
    assert s[-1] == pytest.approx(length) and v[-1] == 0
    assert np.all(np.diff(s) >= -1e-15)                 # never goes back
    assert v.max() <= vmax + 1e-12
    assert np.all(np.abs(np.diff(v)) / DT <= amax * (1 + 1e-6))
    assert np.allclose(np.diff(s) / DT, (v[1:] + v[:-1]) / 2, atol=amax * DT)  # v is s'


def test_trapezoid_short_move_is_a_triangle():
    p = Trapezoid(0.01, 0.5, 2.0)
    assert p.vpeak == pytest.approx(math.sqrt(0.01 * 2.0)) and p.t_cruise == pytest.approx(0.0)
    assert p.duration == pytest.approx(2 * math.sqrt(0.01 / 2.0))


def test_quaternion_round_trip_and_slerp_halfway():
    rng = np.random.default_rng(7)
    r = np.array([rpy_matrix(*a) for a in rng.uniform(-3, 3, (100, 3))])
    assert np.allclose(quaternion_to_matrix(matrix_to_quaternion(r)), r, atol=1e-12)
    q0, q1 = matrix_to_quaternion(r[:50]), matrix_to_quaternion(r[50:])
    half = quaternion_to_matrix(slerp(q0, q1, np.full(50, 0.5)))
    # halfway: the same angle from both ends, and together the whole angle
    a0 = np.linalg.norm(rotation_log(half @ r[:50].transpose(0, 2, 1)), axis=1)
    a1 = np.linalg.norm(rotation_log(r[50:] @ half.transpose(0, 2, 1)), axis=1)
    whole = np.linalg.norm(rotation_log(r[50:] @ r[:50].transpose(0, 2, 1)), axis=1)
    assert np.allclose(a0, a1, atol=1e-9) and np.allclose(a0 + a1, whole, atol=1e-9)


def test_linear_move_stays_on_the_line_within_limits():
    start, end = pose([0.4, -0.2, 0.3], [math.pi, 0, 0]), pose([-0.1, -0.5, 0.1], [math.pi, 0.3, 1.0])
    v, a, w, alpha = 0.25, 1.0, 1.0, 2.0
    move = LinearMove(start, end, v, a, w, alpha)
    ts, poses = sample(move.pose, move.duration)
    p = poses[:, :3, 3]
    d = end[:3, 3] - start[:3, 3]
    u = (p - start[:3, 3]) @ d / (d @ d)
    off_line = np.linalg.norm(p - (start[:3, 3] + u[:, None] * d), axis=1)
    assert off_line.max() < 1e-12
    assert np.allclose(poses[0], start, atol=1e-12) and np.allclose(poses[-1], end, atol=1e-12)
    speed = np.linalg.norm(np.diff(p, axis=0), axis=1) / DT
    assert speed.max() <= v * (1 + 1e-6) and speed.max() > 0.9 * v     # it does reach cruise
    assert speed[0] < a * DT * 1.01 and speed[-1] < a * DT * 1.01       # from rest, to rest
    accel = np.abs(np.diff(speed)) / DT
    assert accel.max() <= a * (1 + 1e-3)
    # the orientation turns steadily about one axis, never faster than w
    ang = np.linalg.norm(rotation_log(poses[1:, :3, :3] @ poses[:-1, :3, :3].transpose(0, 2, 1)), axis=1) / DT
    assert ang.max() <= w * (1 + 1e-6)
    # position and orientation share one profile: the same fraction of each at every instant
    frac_angle = np.linalg.norm(rotation_log(poses[:, :3, :3] @ start[:3, :3].T), axis=1) / move.angle
    assert np.allclose(frac_angle, np.clip(u, 0, 1), atol=1e-6)


def test_linear_move_limited_by_rotation():
    start = pose([0.3, 0.0, 0.3], [math.pi, 0, 0])
    end = pose([0.3, 0.0, 0.31], [math.pi, 0, 2.0])                    # 1 cm, 2 rad about z
    move = LinearMove(start, end, 0.25, 1.0, 0.5, 1.0)
    ts, poses = sample(move.pose, move.duration)
    ang = np.linalg.norm(rotation_log(poses[1:, :3, :3] @ poses[:-1, :3, :3].transpose(0, 2, 1)), axis=1) / DT
    assert ang.max() == pytest.approx(0.5, rel=1e-3)
    assert move.duration == pytest.approx(2.0 / 0.5 + 0.5 / 1.0, rel=1e-6)


def test_braking_stops_smoothly_short_of_the_end():
    start, end = pose([0, 0, 0], [0, 0, 0]), pose([1, 0, 0], [0, 0, 0])
    move = LinearMove(start, end, 0.5, 1.0, 1.0, 1.0)
    t_stop = move.duration / 2
    before = move.pose(t_stop)[0, 3]
    move.brake(t_stop)
    ts, poses = sample(move.pose, move.duration)
    x = poses[:, 0, 3]
    v = np.diff(x) / DT
    assert np.abs(np.diff(v)).max() / DT <= 1.0 * (1 + 1e-3)
    assert x[-1] == pytest.approx(before + 0.5 ** 2 / 2, abs=1e-9) and x[-1] < 1.0
    assert v[-1] == pytest.approx(0.0, abs=1e-3)


def test_joint_move_synchronised_and_within_limits():
    q0 = np.array([0.0, -1.0, 1.0, 0.0, 1.0, 0.0])
    q1 = np.array([2.0, -1.5, 0.2, 0.1, 1.0, -3.0])
    vmax = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])
    move = JointMove(q0, q1, vmax, 3.0)
    ts, q = sample(move.joints, move.duration)
    assert np.allclose(q[0], q0) and np.allclose(q[-1], q1)
    v = np.diff(q, axis=0) / DT
    assert np.all(np.abs(v) <= vmax * (1 + 1e-6))
    assert np.abs(np.diff(v, axis=0)).max() / DT <= 3.0 * (1 + 1e-3)
    # every moving joint is still before the start and after the end, and moving in between
    moving = q1 != q0
    first_arrival = [ts[np.argmax(np.abs(q[:, k] - q1[k]) < 1e-12)] for k in np.nonzero(moving)[0]]
    assert np.allclose(first_arrival, first_arrival[0], atol=2 * DT)
    assert first_arrival[0] == pytest.approx(move.duration, abs=2 * DT)
    # one profile in u for all joints: u' <= 1/2 is set by the pan (2 rad at 1 rad/s), u'' <= 1 by
    # wrist_3 (3 rad at 3 rad/s^2): 1/0.5 + 0.5/1 s, and the pan does reach its speed limit
    assert move.duration == pytest.approx(2.5, rel=1e-6)
    assert np.abs(v[:, 0]).max() == pytest.approx(1.0, rel=1e-3)


def test_joint_move_of_nothing_takes_no_time():
    q = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    move = JointMove(q, q, 1.0, 1.0)
    assert move.duration == 0 and np.array_equal(move.joints(0.5), q)
