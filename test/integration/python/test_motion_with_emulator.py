"""The motion controller's joint data controller against the real emulated robots: the emulator
binary (no ROS, realtime) runs three arms whose low-level controllers listen on loopback UDP;
the controller tracks lines on all three at 125 Hz of wall time, keeps commanding while idle,
and aborts and holds when the arm's watchdog has stopped it."""
import os
import subprocess
import time

import numpy as np
import pytest

from conftest import EMULATOR_BIN, MODELS, free_ports
from motion_control import udp_robot as u
from motion_control.controller import Arm, JointDataController, Motion
from motion_control.kinematics import Chain
from motion_control.planning import joint_move, linear_move
from motion_control.robot_links import make_links

URDF = os.path.join(MODELS, "robots", "arm5_finger_gripper.urdf")
HOME = [0.0, -1.3, 1.6, -1.87, -1.57, 0.0]
PERIOD = 1 / 125.0


@pytest.fixture(params=["compiled links", "python links"])
def cell(request, tmp_path):
    """An emulator with three arms, and the controller wired to them."""
    ports = free_ports(3, udp=True)
    devices = "".join(
        "  - {type: robot, name: robot_%d, pose: {xyz: [0, %d, 0.5]}, params: {urdf: %s, initial: %s, udp_port: %d}}\n"
        % (k, 2 * k, URDF, HOME, ports[k]) for k in range(3))
    scene = tmp_path / "cell.yaml"
    scene.write_text("scene: {frame_rate: 125, substeps: 4}\ndevices:\n" + devices)
    emu = subprocess.Popen([EMULATOR_BIN, str(scene), "--no-ros", "--mode", "realtime", "--duration", "60",
                            "--out", str(tmp_path / "out")], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
    with open(URDF) as f:
        chain = Chain.from_urdf(f.read())
    arms = [Arm("robot_%d" % k, chain, ("127.0.0.1", ports[k])) for k in range(3)]
    # the links compiled (one socket for all) or the reference (one per robot); the kinematics compiled
    links = make_links([("127.0.0.1", p, 6) for p in ports], compiled=request.param == "compiled links")
    ctl = JointDataController(arms, PERIOD, links=links)
    for a in arms:
        ctl.seed(a.name, np.array(HOME))  # where the scene put them (no joint_states without ROS)
    time.sleep(0.5)  # the emulator binds its sockets at start
    yield ctl, arms, chain, emu
    emu.terminate()
    emu.wait(10)
    ctl.close()


def run(ctl, seconds, until=lambda: False):
    """Control cycles at 125 Hz of wall time, as a motion-control PC runs them. Returns how late
    the latest cycle started (s): this machine is shared, and a stalled test process sends its
    commands in a burst when it resumes."""
    t0 = time.monotonic()
    k = 0
    late = 0.0
    while time.monotonic() - t0 < seconds and not until():
        late = max(late, time.monotonic() - (t0 + k * PERIOD))
        ctl.cycle(k * PERIOD)
        k += 1
        time.sleep(max(0.0, t0 + k * PERIOD - time.monotonic()))
    return late


def until_answered(ctl, arms):
    """Commands until every robot has answered (within seconds: on a loaded machine the emulator
    can take a while to bind its sockets), and a little longer."""
    run(ctl, 5.0, lambda: all(a.state is not None for a in arms))
    run(ctl, 0.1)


def measured(arm):
    return np.array(arm.state.positions[:6])


def test_three_arms_track_lines_through_the_real_robots(cell):
    ctl, arms, chain, emu = cell
    # planned first: a pause in the 125 Hz cycles longer than the robots' 50 ms watchdog
    # (planning three lines can take that) would stop them
    motions, starts = [], []
    for k, arm in enumerate(arms):
        q0 = ctl.commanded(arm.name)
        target = chain.fk(q0)[0]
        starts.append(target[:3, 3].copy())
        target[:3, 3] += [0.1, -0.05 * k, -0.08]
        move, _ = linear_move(chain, q0, target, 0.25, 1.0, 1.0, 2.0)
        motions.append(Motion(move, target))
    until_answered(ctl, arms)
    assert all(a.state is not None and a.state.mode == u.MODE_RUNNING for a in arms), [a.state for a in arms]
    for arm, m in zip(arms, motions):
        ctl.start(arm.name, m, ctl.commanded(arm.name))
    off_line = [0.0] * 3
    behind = []  # wall time minus the robots' sim time: grows when the emulator falls behind
    skipped0 = [a.state.commands_dropped + a.state.frames_clamped for a in arms]

    def watch():
        behind.append(time.monotonic() - max(a.state.sim_time for a in arms))
        for i, (m, a) in enumerate(zip(motions, arms)):
            p = chain.fk(measured(a))[0][:3, 3]  # the arm as the robot reports it
            d = m.target_pose[:3, 3] - starts[i]
            s = np.clip((p - starts[i]) @ d / (d @ d), 0, 1)
            off_line[i] = max(off_line[i], float(np.linalg.norm(p - starts[i] - s * d)))
        return all(m.done.is_set() for m in motions)

    late = run(ctl, 10.0, watch)
    assert all(m.success for m in motions), [m.message for m in motions]
    # within 1 mm of the line while the commands keep their rate. A stall on either side makes
    # the robot brake in a gap of the stream, skip queued targets, or cut a chord in joint
    # space, which is the robot's answer to late commands, not a tracking error: a stall of the
    # test process (more than three cycles late), or of the emulator (realtime: a frame over
    # its period restarts the schedule, so its sim time falls behind the wall clock; the robot
    # counts the commands it dropped and the frames it clamped)
    skipped = [a.state.commands_dropped + a.state.frames_clamped - s for a, s in zip(arms, skipped0)]
    stalled = max(behind) - min(behind)
    steady = late <= 3 * PERIOD and stalled <= 3 * PERIOD and not any(skipped)
    print("off the line (mm):", ["%.3f" % (1e3 * d) for d in off_line], "steady" if steady else "stalled")
    assert max(off_line) < (0.001 if steady else 0.005), (
        off_line, "latest cycle %.0f ms late" % (1e3 * late), "emulator %.0f ms behind" % (1e3 * stalled),
        "dropped or clamped per arm", skipped)
    assert max(m.position_error for m in motions) < 0.0005
    assert max(m.angle_error for m in motions) < np.radians(0.1)
    # idle, the commands go on (the watchdog wants them) and the arms stay running and still.
    # "Arrived" allows the arm to settle (within settle_tol): a late frame in the last cycle
    # carries the stream's slowing on, and the last target then puts the arm back on it.
    run(ctl, 0.1)
    held = [measured(a) for a in arms]
    run(ctl, 0.5)
    for a, q in zip(arms, held):
        assert a.state.mode == u.MODE_RUNNING
        assert np.allclose(measured(a), q, atol=1e-12)


def test_a_watchdog_stop_aborts_the_motion_and_holds_where_the_arm_stopped(cell):
    ctl, arms, chain, emu = cell
    q0 = ctl.commanded("robot_0")
    m = Motion(joint_move(chain, q0, q0 + 0.5, 1.0, 2.0))
    until_answered(ctl, arms)
    ctl.start("robot_0", m, q0)
    run(ctl, 0.4)
    time.sleep(0.2)  # the motion-control PC stalls: no commands for 200 ms, the watchdog is 50 ms
    run(ctl, 1.0, lambda: m.done.is_set())
    assert m.done.is_set() and not m.success and "protective stop" in m.message, m.message
    assert arms[0].state.mode == u.MODE_PROTECTIVE_STOP
    assert np.allclose(arms[0].q_cmd, measured(arms[0]), atol=1e-9)
    # the stall silenced every arm this process drives: idle ones stop as well, and hold
    assert all(a.state.mode == u.MODE_PROTECTIVE_STOP for a in arms)
