"""The compiled kinematics core (motion_control._kinematics_core) against the numpy reference in
motion_control.kinematics and .interpolator, its oracle: same inputs, same results within 1e-9.

Property tests over seeded random chains (1 to 8 joints, revolute and prismatic, random
origins and axes) and the shipped arms, at random joints, near singularities and at rotations
near 0 and pi; each failure names its seed. Then the whole joint data controller, run cycle by
cycle with the compiled core and with the reference on the same lines: the same joint targets.
"""
import math
import os
import socket

import numpy as np
import pytest

from conftest import MODELS
from motion_control import _kinematics_core as core
from motion_control.controller import Arm, JointDataController, Motion
from motion_control.interpolator import LinearMove, linear_poses
from motion_control.kinematics import Chain, DampedLeastSquares, Joint, pose_error, solve_ik, track, transform

TOL = 1e-9
SEEDS = range(40)
ARMS = [os.path.join(MODELS, "robots", f) for f in ("arm5_finger_gripper.urdf", "arm5_wide_gripper.urdf")]


def random_rotation(rng, angle=None):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0, math.pi) if angle is None else angle
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def random_chain(rng):
    n = int(rng.integers(1, 9))
    joints = []
    for i in range(n):
        kind = "prismatic" if rng.random() < 0.2 else "revolute"
        axis = rng.normal(size=3)
        joints.append(Joint("j%d" % i, kind, "l%d" % i, "l%d" % (i + 1),
                            transform(rng.uniform(-0.5, 0.5, 3), rng.uniform(-math.pi, math.pi, 3)),
                            axis / np.linalg.norm(axis), -math.pi, math.pi, 3.0))
    return Chain(joints, transform(rng.uniform(-0.2, 0.2, 3), rng.uniform(-math.pi, math.pi, 3)))


def shipped_arm(path):
    with open(path) as f:
        return Chain.from_urdf(f.read())


def chains(seed):
    rng = np.random.default_rng(seed)
    return rng, [random_chain(rng)] + [shipped_arm(p) for p in ARMS]


def close(a, b, what, seed):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, "seed %d, %s: shapes %s and %s" % (seed, what, a.shape, b.shape)
    worst = float(np.max(np.abs(a - b))) if a.size else 0.0
    assert worst <= TOL, "seed %d, %s: compiled and reference differ by %.3g" % (seed, what, worst)


@pytest.mark.parametrize("seed", SEEDS)
def test_frames_jacobian_and_fk_equal_the_reference(seed):
    rng, cs = chains(seed)
    for chain in cs:
        q = rng.uniform(-math.pi, math.pi, (int(rng.integers(1, 6)), chain.n))
        frames, tool = chain.frames(q)
        got_frames, got_tool = chain.compiled.frames(q)
        close(got_frames, frames, "joint frames", seed)
        close(got_tool, tool, "tool pose", seed)
        close(chain.compiled.jacobian(q), chain.jacobian(q), "jacobian", seed)


def rotation_pairs(rng, angles):
    current, target = np.tile(np.eye(4), (len(angles), 1, 1)), np.tile(np.eye(4), (len(angles), 1, 1))
    for i, a in enumerate(angles):
        current[i, :3, :3] = random_rotation(rng)
        target[i, :3, :3] = random_rotation(rng, a) @ current[i, :3, :3]
        current[i, :3, 3], target[i, :3, 3] = rng.normal(size=3), rng.normal(size=3)
    return current, target


@pytest.mark.parametrize("seed", SEEDS)
def test_pose_error_equals_the_reference_also_near_0(seed):
    rng = np.random.default_rng(seed)
    angles = list(rng.uniform(0, math.pi - 0.01, 5)) + [0.0, 1e-8, 5e-7, 2e-6]
    current, target = rotation_pairs(rng, angles)
    close(core.pose_error(current, target), pose_error(current, target), "pose error", seed)


@pytest.mark.parametrize("seed", SEEDS)
def test_pose_error_near_a_half_turn_is_as_close_as_the_rotation_log_is_conditioned(seed):
    # Within 1e-4 of pi the angle comes from acos near -1, so one rounding of the trace moves it
    # by sqrt(eps) (1.5e-8); just outside, the axis factor angle / sin(angle) turns one ulp of
    # the cosine into eps / (pi - angle)^2 of the result (5e-9 at 2e-4 from pi). Both
    # implementations are that far from the exact value, so that is how close they can agree.
    rng = np.random.default_rng(seed)
    angles = [math.pi, math.pi - 1e-6, math.pi - 5e-5, math.pi - 2e-4, math.pi - 1e-3]
    current, target = rotation_pairs(rng, angles)
    diff = np.max(np.abs(core.pose_error(current, target) - pose_error(current, target)), axis=1)
    bound = [4e-8, 4e-8, 4e-8, 2e-8, 1e-9]
    assert np.all(diff <= bound), "seed %d: differences %s, bounds %s" % (seed, diff, bound)


@pytest.mark.parametrize("seed", SEEDS)
def test_dls_step_equals_the_reference_at_and_away_from_singularities(seed):
    # Two correct solvers of (J J^T + lambda^2 I) x = dx differ by about cond * eps * |dq|, and
    # lambda itself comes from the manipulability sqrt(det(J J^T)): exactly at a singularity
    # that determinant is pure rounding (1e-18 instead of 0), its rounding differs between two
    # LU factorisations, and lambda moves by a relative 1e-8. So the step is held to 1e-9 on
    # the shipped arms away from singularities, and relative to its size elsewhere.
    rng, cs = chains(seed)
    for chain in cs:
        for dls in (DampedLeastSquares(), DampedLeastSquares(error_ref=None), DampedLeastSquares(w0=10.0)):
            q = rng.uniform(-math.pi, math.pi, (4, chain.n))
            if chain.n == 6:
                q[0, 4] = 0.0           # the shipped arms' wrist singularity
            j = chain.jacobian(q)
            dx = rng.normal(size=(4, 6)) * rng.choice([1e-6, 1e-3, 0.05])
            got, want = dls.compiled.step(j, dx), dls.step(j, dx)
            size = np.linalg.norm(want, axis=1)
            rel = np.max(np.abs(got - want), axis=1) / np.maximum(size, 1e-300)
            assert np.all(rel <= 1e-6), "seed %d: dls step differs by a relative %s" % (seed, rel)
            if chain.n == 6 and dls.w0 < 1:
                close(got[1:], want[1:], "dls step away from the singularity", seed)


@pytest.mark.parametrize("seed", SEEDS)
def test_track_and_solve_ik_equal_the_reference(seed):
    rng, cs = chains(seed)
    dls = DampedLeastSquares()
    for chain in cs:
        r = int(rng.integers(1, 5))
        q0 = rng.uniform(-2.5, 2.5, (r, chain.n))
        # a path pose a cycle's step away, as the controller asks (and some far away)
        target = chain.fk(q0 + rng.normal(scale=rng.choice([1e-4, 1e-2, 0.3]), size=q0.shape))
        max_dq = rng.uniform(0.001, 0.05, chain.n)
        for got, want, what in zip(track(chain, q0, target, dls, 3, 1e-7, max_dq),
                                   track(chain, q0, target, dls, 3, 1e-7, max_dq, compiled=False),
                                   ("q", "tool", "position error", "angle error")):
            close(got, want, "track: " + what, seed)
        got = solve_ik(chain, target, q0, dls, iterations=30, max_step=0.2)
        want = solve_ik(chain, target, q0, dls, iterations=30, max_step=0.2, compiled=False)
        assert np.array_equal(got[1], want[1]), "seed %d: converged %s vs %s" % (seed, got[1], want[1])
        for g, w, what in zip(got[:1] + got[2:], want[:1] + want[2:], ("q", "position error", "angle error")):
            close(g, w, "solve_ik: " + what, seed)


@pytest.mark.parametrize("seed", SEEDS)
def test_line_poses_equal_the_reference(seed):
    rng = np.random.default_rng(seed)
    moves, times = [], []
    for k in range(5):
        start, end = np.eye(4), np.eye(4)
        start[:3, :3] = random_rotation(rng)
        # also no turn at all, and a half turn (the slerp's two special cases)
        end[:3, :3] = random_rotation(rng, [None, 0.0, math.pi][k % 3]) @ start[:3, :3]
        start[:3, 3], end[:3, 3] = rng.normal(size=3), rng.normal(size=3)
        moves.append(LinearMove(start, end, 0.5, 1.0, 1.0, 2.0))
        times.append(rng.uniform(-0.1, 1.2) * moves[-1].duration)
    close(linear_poses(moves, times), linear_poses(moves, times, compiled=False), "line poses", seed)


def test_bad_shapes_are_clear_errors():
    chain = shipped_arm(ARMS[0])
    with pytest.raises(ValueError, match=r"q: expected an array of shape \(R, 6\), got \(2, 5\)"):
        chain.compiled.frames(np.zeros((2, 5)))
    with pytest.raises(ValueError, match="max_dq"):
        chain.compiled.track(np.zeros((1, 6)), chain.fk(np.zeros(6)), DampedLeastSquares().compiled, 3, 1e-7,
                             np.ones(5))
    with pytest.raises(ValueError, match="not the same number"):
        core.pose_error(np.tile(np.eye(4), (2, 1, 1)), np.tile(np.eye(4), (3, 1, 1)))


@pytest.fixture
def sink():
    """A socket that only listens: the controllers' commands go out over real UDP, and no robot
    answers (the comparison is of what they command, cycle by cycle)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    yield s.getsockname()[1]
    s.close()


@pytest.mark.parametrize("seed", range(8))
def test_the_controller_commands_the_same_joints_compiled_and_in_numpy(seed, sink):
    rng = np.random.default_rng(seed)
    chain = shipped_arm(ARMS[0])
    homes = [np.array([0.0, -1.3, 1.6, -1.87, -1.57, 0.0]) + rng.uniform(-0.2, 0.2, 6) for _ in range(3)]
    controllers = []
    for compiled in (True, False):
        # three arms on one listening port: only the links' refusal of one robot twice stands in
        # the way, so each arm gets a host of its own on loopback (127.0.0.k)
        arms = [Arm("robot_%d" % k, chain, ("127.0.0.%d" % (k + 1), sink)) for k in range(3)]
        ctl = JointDataController(arms, 1 / 125.0, compiled=compiled)
        for arm, home in zip(arms, homes):
            ctl.seed(arm.name, home)
        controllers.append(ctl)
    for k, home in enumerate(homes):
        start = chain.fk(home)[0]
        end = start.copy()
        end[:3, 3] += rng.uniform(-0.1, 0.1, 3)
        end[:3, :3] = random_rotation(rng, rng.uniform(0, 0.5)) @ start[:3, :3]
        for ctl in controllers:
            ctl.start("robot_%d" % k, Motion(LinearMove(start, end, 0.25, 1.0, 1.0, 2.0)), home)
    for cycle in range(250):
        now = cycle / 125.0
        for ctl in controllers:
            ctl.cycle(now)
        for name in controllers[0].arms:
            got, want = controllers[0].arms[name].q_cmd, controllers[1].arms[name].q_cmd
            close(got, want, "%s at cycle %d" % (name, cycle), seed)
    assert all(a.tracking_misses == 0 for a in controllers[0].arms.values())
    for ctl in controllers:
        ctl.close()
