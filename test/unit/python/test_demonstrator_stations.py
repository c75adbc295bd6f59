"""The demonstrator's taught stations (models/demonstrator/stations.yaml, written with the scene
by make_demonstrator.py) can be reached: every taught pose, tool pointing down, with approach
heights above it, is within the shipped arm's reach and joint limits, starting from the arms'
home configuration, with a margin from singularities (solved by the motion controller's own
inverse kinematics)."""
import os

import numpy as np
import pytest
import yaml

from conftest import MODELS
from motion_control.kinematics import Chain, DampedLeastSquares, solve_ik

HOME = np.array([0, -1.5708, 1.5708, -1.5708, -1.5708, 0])
STATIONS = os.path.join(MODELS, "demonstrator", "stations.yaml")


@pytest.fixture(scope="module")
def chain():
    with open(os.path.join(MODELS, "robots", "arm5_finger_gripper.urdf")) as f:
        return Chain.from_urdf(f.read())


def tool_down(chain, xyz):
    t = chain.fk(HOME)[0].copy()  # the home orientation: tool straight down
    t[:3, 3] = xyz
    return t


def taught_points():
    st = yaml.safe_load(open(STATIONS))
    pts = []
    for c in st["cells"]:
        pts.append((c["robot"], "box", c["box_at_robot_base"]))
        pts += [(c["robot"], "slot", s) for s in c["layout_slots_base"]]
    for u in st["unloaders"]:
        pts.append((u["robot"], "hook", u["hook_base"]))
        pts += [(u["robot"], "agv slot", s) for s in u["agv_slots_base"]]
    return pts


@pytest.mark.parametrize("robot,what,xyz", taught_points())
def test_every_taught_pose_is_reachable_with_its_approach(chain, robot, what, xyz):
    for lift in (0.02, 0.1, 0.15):  # grasp or release height, approach and retreat
        p = np.array(xyz, dtype=float) + [0, 0, lift]
        q, ok, ep, er = solve_ik(chain, tool_down(chain, p), HOME, DampedLeastSquares(), iterations=300)
        assert ok[0], ("%s cannot reach its %s at %s + %.2f m (%.4f m, %.4f rad off)"
                       % (robot, what, xyz, lift, ep[0], er[0]))
        for j, v in zip(chain.joints, q[0]):
            assert j.lower + 0.05 < v < j.upper - 0.05, "%s: joint %s at its limit for the %s" % (robot, j.name, what)
        jac = chain.jacobian(q)[0]
        assert np.linalg.svd(jac, compute_uv=False).min() > 0.02, "%s: near a singularity at its %s" % (robot, what)


def test_the_generated_files_are_up_to_date():
    import subprocess
    import sys
    import tempfile
    import shutil
    src = os.path.join(MODELS, "demonstrator", "make_demonstrator.py")
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(src, tmp)
        subprocess.run([sys.executable, os.path.join(tmp, "make_demonstrator.py")], check=True, capture_output=True)
        for name in ("demonstrator.yaml", "stations.yaml"):
            assert open(os.path.join(tmp, name)).read() == open(os.path.join(MODELS, "demonstrator", name)).read(), \
                "%s is stale: run models/demonstrator/make_demonstrator.py" % name
