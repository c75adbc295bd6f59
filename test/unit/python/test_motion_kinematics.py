"""motion_control.kinematics on the shipped arm: FK against the DH formulas, the Jacobian
against finite differences, batching, and the damped least squares inverse."""
import math
import os

import numpy as np
import pytest

from motion_control.kinematics import Chain, DampedLeastSquares, pose_error, solve_ik

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
URDF = os.path.join(ROOT, "models", "robots", "arm5_finger_gripper.urdf")

# The arm's standard DH parameters, written out again here (not imported from make_urdf.py):
# the test must not share a mistake with the generator.
DH_D = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823]
DH_A = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0]
DH_ALPHA = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]
TCP_OFFSET = 0.085          # finger gripper: tcp on the flange's z

# The URDF writes angles with 6 significant digits (1.5708 for pi/2): 4e-6 rad, a few um.
URDF_ROUNDING = 2e-5


def dh_fk(q):
    """tool0 pose by the textbook product of Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    t = np.eye(4)
    for theta, d, a, alpha in zip(q, DH_D, DH_A, DH_ALPHA):
        ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
        t = t @ np.array([[ct, -st * ca, st * sa, a * ct],
                          [st, ct * ca, -ct * sa, a * st],
                          [0, sa, ca, d],
                          [0, 0, 0, 1]])
    return t


@pytest.fixture(scope="module")
def arm():
    with open(URDF) as f:
        text = f.read()
    return Chain.from_urdf(text, "base_link", "tcp"), Chain.from_urdf(text, "base_link", "tool0")


def test_chain_joints_and_limits(arm):
    tcp, _ = arm
    assert tcp.names == ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
    assert np.allclose(tcp.velocity, math.pi, atol=1e-5)
    assert tcp.upper[2] == pytest.approx(math.pi, abs=1e-5) and tcp.lower[2] == pytest.approx(-math.pi, abs=1e-5)


def test_zero_pose_is_the_known_ur5_value(arm):
    tcp, tool0 = arm
    t = tool0.fk(np.zeros(6))[0]
    assert t[:3, 3] == pytest.approx([-0.81725, -0.19145, -0.005491], abs=URDF_ROUNDING)
    # the tcp is 85 mm further along tool0's z, which points along -y of the base at q = 0
    assert tcp.fk(np.zeros(6))[0][:3, 3] == pytest.approx([-0.81725, -0.19145 - TCP_OFFSET, -0.005491],
                                                          abs=URDF_ROUNDING)


def test_fk_matches_dh_at_random_joints(arm):
    tcp, tool0 = arm
    rng = np.random.default_rng(1)
    q = rng.uniform(-math.pi, math.pi, (200, 6))
    got0, got = tool0.fk(q), tcp.fk(q)
    for i in range(len(q)):
        ref = dh_fk(q[i])
        assert np.allclose(got0[i], ref, atol=URDF_ROUNDING), i
        ref_tcp = ref @ np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, TCP_OFFSET], [0, 0, 0, 1]])
        assert np.allclose(got[i], ref_tcp, atol=URDF_ROUNDING), i


def test_batched_fk_equals_one_robot_at_a_time(arm):
    tcp, _ = arm
    q = np.random.default_rng(2).uniform(-3, 3, (50, 6))
    batch = tcp.fk(q)
    jac = tcp.jacobian(q)
    for i in range(len(q)):
        assert np.array_equal(batch[i], tcp.fk(q[i])[0])
        assert np.allclose(jac[i], tcp.jacobian(q[i:i + 1])[0], atol=1e-15)


def test_jacobian_against_finite_differences(arm):
    tcp, _ = arm
    rng = np.random.default_rng(3)
    h = 1e-6
    for q in rng.uniform(-math.pi, math.pi, (20, 6)):
        j = tcp.jacobian(q)[0]
        t0 = tcp.fk(q)
        for k in range(6):
            dq = np.zeros(6)
            dq[k] = h
            # central difference of the pose: the twist per radian of joint k
            tw = (pose_error(t0, tcp.fk(q + dq)) - pose_error(t0, tcp.fk(q - dq))) / (2 * h)
            assert np.allclose(j[:, k], tw[0], atol=1e-6), (q, k)


def reachable_targets(chain, n, seed):
    """Poses that the arm can reach (FK of random joints) and a start near, but not at, them."""
    rng = np.random.default_rng(seed)
    q_goal = rng.uniform(-math.pi, math.pi, (n, 6))
    q_goal[:, 2] = rng.uniform(-2.8, 2.8, n)
    q_goal[:, 4] = np.where(rng.random(n) < 0.5, 1, -1) * rng.uniform(0.3, 2.8, n)   # not at the wrist singularity
    return chain.fk(q_goal), q_goal + rng.uniform(-0.3, 0.3, (n, 6))


def test_dls_converges_to_reachable_poses(arm):
    tcp, _ = arm
    target, q0 = reachable_targets(tcp, 100, 4)
    q, ok, ep, er = solve_ik(tcp, target, q0, tol_pos=1e-6, tol_rot=1e-6, iterations=200)
    assert ok.all(), (ep.max(), er.max())
    err = pose_error(tcp.fk(q), target)
    assert np.linalg.norm(err[:, :3], axis=1).max() < 1e-5
    assert np.linalg.norm(err[:, 3:], axis=1).max() < 1e-5


def test_dls_step_is_bounded_at_the_wrist_singularity(arm):
    tcp, _ = arm
    dls = DampedLeastSquares()
    # wrist_2 = 0: wrist_1 and wrist_3 are parallel, the Jacobian loses rank
    q = np.array([[0.3, -1.2, 1.5, -1.9, 0.0, 0.4]])
    j = tcp.jacobian(q)
    assert np.linalg.matrix_rank(j[0], tol=1e-9) == 5
    lam2, w = dls.damping(j)
    assert w[0] < 1e-6 and lam2[0] == pytest.approx(dls.lambda_max ** 2, rel=1e-3)
    rng = np.random.default_rng(5)
    for _ in range(50):
        dx = rng.normal(size=(1, 6))
        dx *= 0.01 / np.linalg.norm(dx)        # a 1 cm / 0.01 rad request in any direction
        dq = dls.step(j, dx)
        # |dq| <= |dx| / (2 lambda) for the damped directions; the others are the arm's own
        assert np.all(np.isfinite(dq)) and np.linalg.norm(dq) < 0.5
    # and it still makes progress there: tracking a small line through the singularity stays bounded
    target = tcp.fk(q)
    target[:, :3, 3] += [0.0, 0.0, 0.02]
    qs = q.copy()
    for _ in range(50):
        t = tcp.frames(qs)
        qs = qs + dls.step(tcp.jacobian(qs, t), pose_error(t[1], target))
        assert np.all(np.abs(qs - q) < 1.0)
    assert np.linalg.norm(pose_error(tcp.fk(qs), target)[0, :3]) < 1e-4


def test_a_pose_out_of_reach_does_not_converge(arm):
    tcp, _ = arm
    target = tcp.fk(np.zeros(6))
    target[:, :3, 3] = [2.0, 0.0, 0.5]
    q, ok, ep, er = solve_ik(tcp, target, np.array([[0, -1.0, 1.0, -1.5, 1.5, 0]]), iterations=100)
    assert not ok[0] and ep[0] > 0.5
    assert np.all(np.isfinite(q))


def test_unknown_tool_link_is_a_clear_error():
    with open(URDF) as f:
        text = f.read()
    with pytest.raises(ValueError, match="no chain from 'base_link' to 'flange_x'"):
        Chain.from_urdf(text, "base_link", "flange_x")
