"""motion_control.pose_msgs, the one home of pose <-> matrix for the motion controller and the
production controllers: round trips, a half turn (where the trace is -1) included."""
import math

import numpy as np

from motion_control.kinematics import rpy_matrix
from motion_control.pose_msgs import matrix_to_pose, pose_to_matrix


def test_round_trips_and_half_turns():
    rng = np.random.default_rng(5)
    cases = [(0, 0, 0), (math.pi, 0, 0), (0, math.pi, 0), (0, 0, math.pi), (math.pi, 0, math.pi / 2)]
    cases += [tuple(rng.uniform(-math.pi, math.pi, 3)) for _ in range(50)]
    for rpy in cases:
        t = np.eye(4)
        t[:3, :3] = rpy_matrix(*rpy)
        t[:3, 3] = rng.uniform(-2, 2, 3)
        back = pose_to_matrix(matrix_to_pose(t))
        assert np.allclose(back, t, atol=1e-12), rpy
