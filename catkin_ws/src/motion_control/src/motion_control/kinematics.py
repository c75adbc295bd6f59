"""The arm's kinematics from its URDF: forward kinematics, the geometric Jacobian and a
singularity-robust (damped least squares) inverse, batched over many robots.

Every array has the robots first: joint values (R, N), tool poses (R, 4, 4), Jacobians
(R, 6, N). One motion controller drives up to a hundred arms at 125 Hz; a single robot is just
R = 1.

The numpy code here is the reference. The loops the control cycle and the planner run every
cycle (`track`, `solve_ik`) run compiled by default (motion_control._kinematics_core, the same
arithmetic in C++ with the GIL released): numpy's per-call overhead on 4x4 and 6x6 arrays was
most of a cycle. `compiled=False` runs the reference; the tests hold the two to 1e-9.
"""
import math
import xml.etree.ElementTree as ET

import numpy as np

try:
    from . import _kinematics_core as _core
except ImportError as e:  # pragma: no cover - a source tree that was never built
    raise ImportError("motion_control._kinematics_core is not built (%s): run scripts/build" % e) from e

MOVABLE = ("revolute", "prismatic", "continuous")
_EYE3 = np.eye(3)


def rpy_matrix(roll, pitch, yaw):
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                              math.sin(pitch), math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def transform(xyz=(0, 0, 0), rpy=(0, 0, 0)):
    t = np.eye(4)
    t[:3, :3] = rpy_matrix(*rpy)
    t[:3, 3] = xyz
    return t


class Joint:
    """One URDF joint: its fixed origin in the parent link, then its motion along/about `axis`."""

    def __init__(self, name, kind, parent, child, origin, axis, lower, upper, velocity):
        self.name, self.kind, self.parent, self.child = name, kind, parent, child
        self.origin, self.axis = origin, axis
        self.lower, self.upper, self.velocity = lower, upper, velocity


def _floats(text, default):
    return [float(v) for v in text.split()] if text is not None else list(default)


def parse_urdf(text):
    """Every joint of a URDF, keyed by its child link."""
    root = ET.fromstring(text)
    joints = {}
    for j in root.findall("joint"):
        kind = j.get("type")
        if kind not in MOVABLE and kind != "fixed":
            raise ValueError("joint '%s': type '%s' is not supported (revolute, prismatic, continuous, fixed)"
                             % (j.get("name"), kind))
        o = j.find("origin")
        origin = transform(_floats(o.get("xyz") if o is not None else None, (0, 0, 0)),
                           _floats(o.get("rpy") if o is not None else None, (0, 0, 0)))
        a = j.find("axis")
        axis = np.array(_floats(a.get("xyz") if a is not None else None, (1, 0, 0)))
        if kind in MOVABLE:
            n = np.linalg.norm(axis)
            if n == 0:
                raise ValueError("joint '%s': zero axis" % j.get("name"))
            axis = axis / n
        lim = j.find("limit")
        lower, upper, velocity = -math.inf, math.inf, math.inf
        if lim is not None:
            velocity = float(lim.get("velocity", "inf"))
            if kind != "continuous":
                lower, upper = float(lim.get("lower", "0")), float(lim.get("upper", "0"))
        child = j.find("child").get("link")
        joints[child] = Joint(j.get("name"), kind, j.find("parent").get("link"), child, origin, axis,
                              lower, upper, velocity)
    return joints


class Chain:
    """The serial chain from a base link to a tool link.

    Fixed joints are folded into the next movable joint's origin (and the last ones into
    `tool`), so a cycle multiplies N transforms, not one per URDF joint.
    """

    def __init__(self, joints, tool):
        self.joints = joints                 # movable joints, base to tool
        self.tool = tool                     # fixed transform from the last joint frame to the tool
        self.names = [j.name for j in joints]
        self.n = len(joints)
        self.origins = np.array([j.origin for j in joints])          # (N, 4, 4)
        self.axes = np.array([j.axis for j in joints])               # (N, 3)
        self.revolute = np.array([j.kind != "prismatic" for j in joints])
        self.lower = np.array([j.lower for j in joints])
        self.upper = np.array([j.upper for j in joints])
        self.velocity = np.array([j.velocity for j in joints])
        # Rodrigues' fixed parts per joint, a a^T and [a]x: built once, not every cycle
        self._outer = np.array([np.outer(a, a) for a in self.axes])
        self._cross = np.array([[[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]] for a in self.axes])
        self.compiled = _core.Chain(self.origins, self.axes, self.revolute.tolist(), self.tool)

    @classmethod
    def from_urdf(cls, text, base_link="base_link", tool_link="tcp"):
        by_child = parse_urdf(text)
        path, link = [], tool_link
        while link != base_link:
            if link not in by_child:
                raise ValueError("no chain from '%s' to '%s' in the URDF (stuck at link '%s')"
                                 % (base_link, tool_link, link))
            path.append(by_child[link])
            link = by_child[link].parent
        path.reverse()
        movable, pending = [], np.eye(4)
        for j in path:
            if j.kind == "fixed":
                pending = pending @ j.origin
            else:
                movable.append(Joint(j.name, j.kind, j.parent, j.child, pending @ j.origin, j.axis,
                                     j.lower, j.upper, j.velocity))
                pending = np.eye(4)
        if not movable:
            raise ValueError("the chain from '%s' to '%s' has no movable joint" % (base_link, tool_link))
        return cls(movable, pending)

    def _motion(self, i, qi):
        """(R, 4, 4): joint i's own motion for joint values qi (R,)."""
        r = qi.shape[0]
        m = np.zeros((r, 4, 4))
        m[:, 3, 3] = 1.0
        if self.revolute[i]:
            # Rodrigues: R = I cos + (1 - cos) a a^T + sin [a]x
            c, s = np.cos(qi)[:, None, None], np.sin(qi)[:, None, None]
            m[:, :3, :3] = c * _EYE3 + (1 - c) * self._outer[i] + s * self._cross[i]
        else:
            m[:, :3, :3] = _EYE3
            m[:, :3, 3] = qi[:, None] * self.axes[i]
        return m

    def frames(self, q):
        """Joint frames (R, N, 4, 4) (each after its origin, before its motion) and the tool pose (R, 4, 4)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        r = q.shape[0]
        t = np.broadcast_to(np.eye(4), (r, 4, 4))
        joint_frames = np.empty((r, self.n, 4, 4))
        for i in range(self.n):
            t = t @ self.origins[i]
            joint_frames[:, i] = t
            t = t @ self._motion(i, q[:, i])
        return joint_frames, t @ self.tool

    def fk(self, q):
        """The tool pose in the base frame, (R, 4, 4)."""
        return self.frames(q)[1]

    def jacobian(self, q, frames=None):
        """The geometric Jacobian in the base frame, (R, 6, N): rows vx vy vz wx wy wz."""
        joint_frames, tool = frames if frames is not None else self.frames(q)
        z = joint_frames[:, :, :3, :3] @ self.axes[None, :, :, None]           # (R, N, 3, 1)
        z = z[..., 0]
        p = joint_frames[:, :, :3, 3]                                          # (R, N, 3)
        reach = tool[:, None, :3, 3] - p
        lin = np.where(self.revolute[None, :, None], np.cross(z, reach), z)
        ang = np.where(self.revolute[None, :, None], z, 0.0)
        return np.concatenate([lin, ang], axis=2).transpose(0, 2, 1)

    def within_limits(self, q, margin=0.0):
        """(R,) whether each row of q (R, N) is within the joint limits, `margin` inside them.
        Every control cycle asks: ufuncs and an array method, for numpy's dispatch through
        np.all and atleast_2d cost twice the comparison itself."""
        q = np.asarray(q, dtype=float)
        if q.ndim == 1:
            q = q[None]
        if margin:
            return ((q >= self.lower + margin) & (q <= self.upper - margin)).all(axis=1)
        return ((q >= self.lower) & (q <= self.upper)).all(axis=1)


def rotation_log(r):
    """The rotation vectors (R, 3) of rotation matrices (R, 3, 3): axis times angle, angle in [0, pi]."""
    cos = np.clip((np.trace(r, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0)
    angle = np.arccos(cos)
    v = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], axis=1)
    s = np.sin(angle)
    out = np.empty_like(v)
    small = angle < 1e-6
    near_pi = angle > math.pi - 1e-4
    normal = ~small & ~near_pi
    out[normal] = v[normal] * (angle[normal] / (2 * s[normal]))[:, None]
    out[small] = v[small] / 2              # first order: R ~ I + [w]x
    for i in np.nonzero(near_pi)[0]:
        # sin ~ 0 loses the axis; take it from the symmetric part R + I = 2 a a^T (1 - cos) ~ 2 a a^T
        m = (r[i] + np.eye(3)) / 2
        k = int(np.argmax(np.diag(m)))
        axis = m[:, k] / math.sqrt(max(m[k, k], 1e-12))
        if np.dot(axis, v[i]) < 0:
            axis = -axis
        out[i] = axis * angle[i]
    return out


def pose_error(current, target):
    """(R, 6): the twist that takes `current` to `target` (both (R, 4, 4), base frame):
    position difference, then the rotation vector of target * current^T."""
    dp = target[:, :3, 3] - current[:, :3, 3]
    dr = rotation_log(target[:, :3, :3] @ current[:, :3, :3].transpose(0, 2, 1))
    return np.concatenate([dp, dr], axis=1)


def tool_poses(chain, q, compiled=True):
    """chain.fk(q), compiled by default (numpy: 0.19 ms for one arm, compiled: 4 us)."""
    return chain.compiled.frames(np.atleast_2d(np.asarray(q, dtype=float)))[1] if compiled else chain.fk(q)


def pose_errors(current, target, compiled=True):
    """pose_error, compiled by default."""
    return _core.pose_error(current, target) if compiled else pose_error(current, target)


class DampedLeastSquares:
    """dq = J^T (J J^T + lambda^2 I)^-1 dx, with lambda rising as the manipulability falls.

    Away from singularities (manipulability w >= w0) lambda is 0: an exact Newton step. Below
    w0, lambda^2 grows to lambda_max^2 at w = 0, so the step stays bounded (about
    |dx| / (2 lambda) along the lost direction) instead of exploding.

    The damping is also scaled by min(1, |dx| / error_ref): a damped step only ever closes a
    fraction of the error, so near (not at) a singularity a solve would crawl for hundreds of
    iterations over its last micrometres; with the error-scaled damping the last steps are
    Newton steps, and the bound above still holds (it shrinks with sqrt(|dx|)).
    """

    def __init__(self, w0=0.01, lambda_max=0.05, error_ref=0.01):
        self.w0, self.lambda_max, self.error_ref = w0, lambda_max, error_ref
        self.compiled = _core.DampedLeastSquares(w0, lambda_max, error_ref)

    def damping(self, j, dx=None):
        """(lambda^2 (R,), manipulability (R,)) for Jacobians (R, 6, N) and errors dx (R, 6)."""
        w = np.sqrt(np.abs(np.linalg.det(j @ j.transpose(0, 2, 1))))
        ratio = np.clip(w / self.w0, 0.0, 1.0)
        lam2 = self.lambda_max ** 2 * (1 - ratio) ** 2
        if dx is not None and self.error_ref:
            lam2 = lam2 * np.minimum(1.0, np.linalg.norm(dx, axis=1) / self.error_ref)
        return lam2, w

    def step(self, j, dx):
        """dq (R, N) toward the twists dx (R, 6)."""
        lam2, _ = self.damping(j, dx)
        jjt = j @ j.transpose(0, 2, 1) + lam2[:, None, None] * np.eye(6)
        return (j.transpose(0, 2, 1) @ spd_solve(jjt, dx)[..., None])[..., 0]


def spd_solve(a, b):
    """x with a x = b for symmetric positive definite a (R, n, n), b (R, n).

    Cholesky and two substitutions vectorised over the robots: numpy's batched solve calls
    LAPACK once per matrix and is ten times slower for a fleet of 6x6 systems."""
    chol = np.linalg.cholesky(a)
    n = b.shape[1]
    y = np.empty_like(b)
    for i in range(n):
        y[:, i] = (b[:, i] - np.einsum("rk,rk->r", chol[:, i, :i], y[:, :i])) / chol[:, i, i]
    x = np.empty_like(b)
    for i in reversed(range(n)):
        x[:, i] = (y[:, i] - np.einsum("rk,rk->r", chol[:, i + 1:, i], x[:, i + 1:])) / chol[:, i, i]
    return x


def track(chain, q0, target, dls, iterations, converge_tol, max_dq, compiled=True):
    """The control cycle's step for a group of arms of one model: up to `iterations` DLS steps
    from the commanded joints q0 (R, N) toward the path poses `target` (R, 4, 4), stopping once
    every arm is within converge_tol in every component; then each arm's step scaled down so
    that no joint moves more than max_dq (N,) (the speed limit times the cycle).

    Returns (q (R, N), tool poses (R, 4, 4), position errors (R,), angle errors (R,)).
    """
    if compiled:
        return chain.compiled.track(q0, target, dls.compiled, iterations, converge_tol, max_dq)
    q0 = np.asarray(q0, dtype=float)
    q = q0.copy()
    for _ in range(iterations):
        frames = chain.frames(q)
        err = pose_error(frames[1], target)
        if np.all(np.abs(err) < converge_tol):
            break
        q = q + dls.step(chain.jacobian(q, frames), err)
    over = np.max(np.abs(q - q0) / max_dq, axis=1, keepdims=True)
    q = q0 + (q - q0) / np.maximum(over, 1.0)
    tool = chain.fk(q)
    err = pose_error(tool, target)
    return q, tool, np.linalg.norm(err[:, :3], axis=1), np.linalg.norm(err[:, 3:], axis=1)


def solve_ik(chain, target, q0, dls=None, tol_pos=1e-6, tol_rot=1e-6, iterations=100, max_step=0.5, compiled=True):
    """Joint values reaching the tool poses `target` (R, 4, 4), starting from q0 (R, N).

    Returns (q, converged (R,), position errors (R,), angle errors (R,)). The step is capped at
    `max_step` rad per joint per iteration: far from the goal a full Newton step overshoots
    into another branch of the arm.
    """
    dls = dls or DampedLeastSquares()
    q = np.array(np.atleast_2d(q0), dtype=float)
    target = np.asarray(target).reshape(-1, 4, 4)
    if compiled:
        return chain.compiled.solve_ik(target, q, dls.compiled, tol_pos, tol_rot, iterations, max_step)
    for _ in range(iterations):
        frames = chain.frames(q)
        err = pose_error(frames[1], target)
        ep, er = np.linalg.norm(err[:, :3], axis=1), np.linalg.norm(err[:, 3:], axis=1)
        done = (ep < tol_pos) & (er < tol_rot)
        if done.all():
            return q, done, ep, er
        dq = dls.step(chain.jacobian(q, frames), err)
        biggest = np.max(np.abs(dq), axis=1, keepdims=True)
        dq *= np.minimum(1.0, max_step / np.maximum(biggest, 1e-12))
        q[~done] += dq[~done]
    err = pose_error(chain.fk(q), target)
    ep, er = np.linalg.norm(err[:, :3], axis=1), np.linalg.norm(err[:, 3:], axis=1)
    return q, (ep < tol_pos) & (er < tol_rot), ep, er
