"""Whether a goal can be done, before the arm is asked to: inverse kinematics of a pose, a
straight line followed in small steps, the joint limits and the joints' speed along the line.

A goal that fails here is refused with the reason; the control loop then only runs moves
that are known to be feasible, and its own checks are a safety net, not the plan.
"""
import math

import numpy as np

from .interpolator import JointMove, LinearMove, linear_poses
from .kinematics import DampedLeastSquares, solve_ik

# Limits are checked with a small margin so that tracking noise at the end of a move does not
# make the robot clamp a target.
LIMIT_MARGIN = 1e-4


class Unreachable(Exception):
    """The goal cannot be done; the message says why (the caller adds the robot's name)."""


def _limit_problem(chain, q):
    q = np.ravel(q)
    for i, j in enumerate(chain.joints):
        if q[i] < j.lower + LIMIT_MARGIN or q[i] > j.upper - LIMIT_MARGIN:
            return "joint %s would be at %.4f rad, outside its limits [%.4f, %.4f]" % (j.name, q[i], j.lower, j.upper)
    return None


def joint_move(chain, q_start, q_goal, speed, accel):
    """A joint-space move to q_goal, or Unreachable."""
    q_goal = np.asarray(q_goal, dtype=float)
    if q_goal.shape != (chain.n,):
        raise Unreachable("%d joint values given, the arm has %d (%s)" % (q_goal.size, chain.n, ", ".join(chain.names)))
    if not np.all(np.isfinite(q_goal)):
        raise Unreachable("joint values are not finite")
    problem = _limit_problem(chain, q_goal)
    if problem:
        raise Unreachable(problem)
    # never faster than a joint can go, whatever was asked
    return JointMove(q_start, q_goal, np.minimum(speed, chain.velocity), accel)


def pose_ik(chain, q_start, target, dls=None):
    """Joint values for the tool pose `target`, nearest the branch of q_start, or Unreachable."""
    q, ok, ep, er = solve_ik(chain, target, q_start, dls, tol_pos=1e-6, tol_rot=1e-6, iterations=200)
    if not ok[0]:
        raise Unreachable("inverse kinematics did not converge (still %.4f m and %.4f rad off): the pose is "
                          "out of reach or at a singularity" % (ep[0], er[0]))
    problem = _limit_problem(chain, q[0])
    if problem:
        raise Unreachable(problem)
    return q[0]


def linear_move(chain, q_start, target, speed, accel, angular_speed, angular_accel, dls=None,
                step_m=0.01, step_rad=0.05, min_speed_factor=0.05):
    """A straight-line move from where q_start puts the tool to `target`, checked by following
    it in steps of `step_m` / `step_rad` with the same DLS as the control loop.

    If the joints would outrun their speed limits somewhere on the line (near a singularity
    the Jacobian asks for large joint speeds), the move is slowed down to fit; if it would need
    to be slowed below `min_speed_factor` it is refused: the line passes too close to a
    singularity.  Returns (move, q at the end of the line)."""
    dls = dls or DampedLeastSquares()
    start = chain.fk(q_start)[0]
    move = LinearMove(start, target, speed, accel, angular_speed, angular_accel)
    if move.duration == 0:
        return move, np.asarray(q_start, dtype=float)
    n = max(1, int(math.ceil(max(move.distance / step_m, move.angle / step_rad))))
    # sample in path fraction u; the poses of a unit-duration profile would bias the steps
    us = np.linspace(0.0, 1.0, n + 1)
    q = np.asarray(q_start, dtype=float)
    worst_rate = 0.0                            # max over the line of |dq/du| / joint velocity limit
    for k in range(1, n + 1):
        pose = linear_poses([_AtFraction(move)], [us[k]])[0]
        q_next, ok, ep, er = solve_ik(chain, pose, q, dls, tol_pos=1e-5, tol_rot=1e-5, iterations=30, max_step=0.2)
        if not ok[0]:
            # say which: the goal itself out of reach, or only the line to it
            pose_ik(chain, q, target, dls)
            raise Unreachable("the straight line cannot be followed at %.0f%% of the way (%.4f m, %.4f rad off): "
                              "it passes out of reach or through a singularity" % (100 * us[k], ep[0], er[0]))
        problem = _limit_problem(chain, q_next[0])
        if problem:
            raise Unreachable("at %.0f%% of the line, %s" % (100 * us[k], problem))
        rate = np.max(np.abs(q_next[0] - q) / (us[k] - us[k - 1]) / chain.velocity)
        worst_rate = max(worst_rate, float(rate))
        q = q_next[0]
    # the profile's top speed in u is vpeak; joints then move at rate * vpeak of their limit
    factor = 1.0 / (worst_rate * move.profile.vpeak) if worst_rate * move.profile.vpeak > 0.9 else 1.0
    if factor < 1.0:
        factor *= 0.9
        if factor < min_speed_factor:
            raise Unreachable("the line passes too close to a singularity: the joints would need %.0f times "
                              "their speed limit" % (1 / factor))
        # speeds by the factor, accelerations by its square: a short (triangular) move's top
        # speed is sqrt(length * accel), so that scales it by the factor too
        f2 = factor * factor
        move = LinearMove(start, target, speed * factor, accel * f2, angular_speed * factor, angular_accel * f2)
    return move, q


class _AtFraction:
    """Looks like a move to linear_poses, but its "time" is the path fraction itself."""

    def __init__(self, move):
        self.p0, self.p1, self.q0, self.q1 = move.p0, move.p1, move.q0, move.q1

    def fraction(self, u):
        return u
