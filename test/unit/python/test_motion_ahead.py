"""The joint data controller computing a cycle ahead (cycle(now, ahead=period), as the node runs
it on the robots' state stream): each cycle sends at once what the cycle before computed, then
computes the next. Held to the reference order (compute, then send) over real UDP on loopback,
seeded: what every robot receives is the reference's, command for command, and a motion queued
between cycles starts one cycle later and is otherwise the same; every motion ends as the
reference's does, measured the same."""
import numpy as np
import pytest

from motion_control.controller import Arm, JointDataController, Motion
from motion_control.kinematics import Chain
from motion_control.planning import joint_move, linear_move

from conftest import MODELS
from test_robot_links import SteadyRobots, wait_readable_links

PERIOD = 1 / 125.0
HOME = np.array([0.0, -1.3, 1.6, -1.87, -1.57, 0.0])


def plan(chain, rng, n):
    """n arms: a start, a motion (line or joint move) and the cycle it is queued before."""
    out = []
    for k in range(n):
        q = HOME + rng.uniform(-0.15, 0.15, 6)
        if rng.uniform() < 0.7:
            target = chain.fk(q)[0]
            target[:3, 3] += rng.uniform(-0.08, 0.08, 3)
            move, _ = linear_move(chain, q, target, 0.25, 1.0, 1.0, 2.0)
        else:
            target = None
            move = joint_move(chain, q, q + rng.uniform(-0.3, 0.3, 6), 0.5, 1.0)
        out.append((q, move, target, 0 if k % 2 == 0 else int(rng.integers(1, 40))))
    return out


def run(chain, arms_plan, ahead, cycles=600):
    n = len(arms_plan)
    robots = SteadyRobots(n, 6)
    arms = [Arm("robot_%d" % k, chain, ("127.0.0.1", r.port)) for k, r in enumerate(robots.robots)]
    ctl = JointDataController(arms, PERIOD)
    motions = [Motion(move, target) for _, move, target, _ in arms_plan]
    for arm, (q, _, _, _) in zip(arms, arms_plan):
        ctl.seed(arm.name, q)
    ended = {}
    for cycle in range(cycles):
        for arm, m, (q, _, _, queued) in zip(arms, motions, arms_plan):
            if queued == cycle:
                ctl.start(arm.name, m, q)
        ctl.cycle(cycle * PERIOD, ahead)
        ended.update({k: cycle for k, m in enumerate(motions) if m.done.is_set() and k not in ended})
        if len(ended) == n and cycle > max(p[3] for p in arms_plan) + 5:
            break
        robots.serve()
        wait_readable_links(ctl.links, 0.05)
    ctl.close()
    robots.close()
    return robots.received, motions, ended


def same(a, b, tol=1e-6):
    """Command for command within `tol` (rad): the lines' DLS runs in one batch for all the arms
    on lines and stops once every arm in it is within 1e-7 of its path, so an arm's neighbours in
    the batch, which differ when one starts a cycle later, move its commands by up to that."""
    return len(a) == len(b) and all(np.max(np.abs(x - y)) <= tol for x, y in zip(a, b))


@pytest.mark.parametrize("seed", range(10))
def test_computed_ahead_the_robots_get_the_reference_commands(seed):
    rng = np.random.default_rng(seed)
    chain = Chain.from_urdf(open(MODELS + "/robots/arm5_finger_gripper.urdf").read())
    arms_plan = plan(chain, rng, int(rng.integers(2, 7)))
    ref, ref_motions, ref_ended = run(chain, arms_plan, None)
    got, motions, ended = run(chain, arms_plan, PERIOD)
    for k, (q, _, _, queued) in enumerate(arms_plan):
        where = "seed %d, robot_%d (queued before cycle %d)" % (seed, k, queued)
        assert ref_motions[k].success, (where, ref_motions[k].message)
        assert motions[k].success, (where, motions[k].message)
        if queued == 0:  # queued before the first cycle: it starts in it either way
            assert ended[k] == ref_ended[k], where
            n = min(len(got[k]), len(ref[k]))
            assert same(got[k][:n], ref[k][:n]), where
        else:            # the cycle before had computed its hold already: one cycle later
            assert ended[k] == ref_ended[k] + 1, where
            n = min(len(got[k]) - 1, len(ref[k]))
            assert same(got[k][queued + 1:n + 1], ref[k][queued:n]), where
            assert same(got[k][:queued + 1], [q] * (queued + 1), 0.0), where
        assert abs(motions[k].position_error - ref_motions[k].position_error) < 1e-9, where
        assert abs(motions[k].angle_error - ref_motions[k].angle_error) < 1e-9, where
