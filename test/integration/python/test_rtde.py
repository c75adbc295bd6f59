"""The robot's RTDE face against the client robot programs use (ur_rtde 1.6.5 from PyPI, in the
venv scripts/setup-test-venv makes) and against raw sockets: two arms on two loopback addresses
at once, the joints and the tool as the arm's own UDP state and the URDF's kinematics give
them, the gripper on digital output 0, recipes with unknown variables, frequencies, refused
inputs, and garbage that the emulator outlives. ur_rtde always dials port 30004, so each arm
listens on its own loopback address, as two real controllers would on their own hosts."""
import json
import math
import os
import random
import socket
import struct
import subprocess
import time

import numpy as np
import pytest

from conftest import EMULATOR_BIN, MODELS, free_ports, stop_group
from motion_control.controller import Arm, JointDataController, Motion
from motion_control.kinematics import Chain
from motion_control.planning import joint_move
from ur_rtde_client import MISSING, rtde_io, rtde_receive

# With pytest-xdist (scripts/test runs two workers), these take turns on one: each binds RTDE's
# fixed port 30004 on the same two loopback addresses.
pytestmark = pytest.mark.xdist_group("rtde")

URDF = os.path.join(MODELS, "robots", "arm5_finger_gripper.urdf")
HOMES = [[0.0, -1.3, 1.6, -1.87, -1.57, 0.0], [0.3, -1.2, 1.5, -1.8, -1.57, 0.2]]
ADDRESSES = ["127.0.0.21", "127.0.0.22"]
PORT = 30004
PERIOD = 1 / 125.0


def needs_client():
    if rtde_receive is None:
        pytest.fail(MISSING)


def cell(tmp_path, extra=""):
    udp = free_ports(2, udp=True)
    devices = "".join(
        "  - {type: robot, name: robot_%d, pose: {xyz: [0, %d, 0.5]}, params: {urdf: %s, initial: %s, "
        "udp_port: %d, rtde_port: %d, rtde_address: %s}}\n" % (k, 2 * k, URDF, HOMES[k], udp[k], PORT, ADDRESSES[k])
        for k in range(2))
    scene = tmp_path / "cell.yaml"
    scene.write_text("include: [%s]\nscene: {frame_rate: 125, substeps: 4}\n%sdevices:\n%s"
                     % (os.path.join(MODELS, "workpieces", "types.yaml"), extra, devices))
    out = tmp_path / "out"
    proc = subprocess.Popen([EMULATOR_BIN, str(scene), "--no-ros", "--mode", "realtime", "--duration", "120",
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    t0 = time.monotonic()
    while True:  # up once both arms listen
        try:
            for a in ADDRESSES:
                socket.create_connection((a, PORT), timeout=1).close()
            break
        except OSError:
            assert proc.poll() is None, proc.stdout.read()
            assert time.monotonic() - t0 < 20, "RTDE never listened"
            time.sleep(0.1)
    return proc, out, udp


def events(out, kind=None):
    with open(out / "events.jsonl") as f:
        evs = [json.loads(line) for line in f]
    return [e for e in evs if kind is None or e["event"] == kind]


def wait_for(cond, timeout=5.0, what="a condition"):
    t0 = time.monotonic()
    while not cond():
        assert time.monotonic() - t0 < timeout, "timed out waiting for " + what
        time.sleep(0.01)


@pytest.fixture
def plant(tmp_path):
    proc, out, udp = cell(tmp_path)
    yield proc, out, udp
    stop_group(proc)


class Raw:
    """An RTDE client on a bare socket, for what a library would not send."""

    def __init__(self, address, version=2):
        self.s = socket.create_connection((address, PORT), timeout=5)
        self.buf = b""
        if version:
            t, p = self.ask(ord("V"), struct.pack(">H", version))
            assert (t, p) == (ord("V"), b"\x01")

    def send(self, kind, payload=b""):
        self.s.sendall(struct.pack(">HB", 3 + len(payload), kind) + payload)

    def recv(self):
        while True:
            if len(self.buf) >= 3:
                size, kind = struct.unpack(">HB", self.buf[:3])
                if len(self.buf) >= size:
                    p, self.buf = self.buf[3:size], self.buf[size:]
                    return kind, p
            data = self.s.recv(65536)
            assert data, "the server closed the connection"
            self.buf += data

    def until(self, kind):
        """The next package of this type, past the data packages and others before it."""
        while True:
            t, p = self.recv()
            if t == kind:
                return p

    def ask(self, kind, payload=b""):
        """Sends and returns the reply (of the same type), past data packages and messages."""
        self.send(kind, payload)
        return kind, self.until(kind)

    def outputs(self, names, frequency):
        t, p = self.ask(ord("O"), struct.pack(">d", frequency) + ",".join(names).encode())
        assert t == ord("O")
        return p[0], p[1:].decode().split(",")

    def close(self):
        self.s.close()


def text_message(p):
    n = p[0]
    return p[1:1 + n].decode()


def test_ur_rtde_reads_both_arms_while_one_moves(plant):
    needs_client()
    proc, out, udp = plant
    with open(URDF) as f:
        chain = Chain.from_urdf(f.read())
    arm = Arm("robot_0", chain, ("127.0.0.1", udp[0]))
    ctl = JointDataController([arm], PERIOD)
    ctl.seed("robot_0", np.array(HOMES[0]))
    receivers = [rtde_receive.RTDEReceiveInterface(a) for a in ADDRESSES]
    try:
        wait_for(lambda: all(r.getTimestamp() > 0 for r in receivers), what="data packages")
        assert np.allclose(receivers[1].getActualQ(), HOMES[1], atol=1e-12)  # each address its own arm
        move = Motion(joint_move(chain, np.array(HOMES[0]), np.array(HOMES[0]) + [0.4, 0.2, -0.3, 0.2, 0.3, -0.5],
                                 1.0, 2.0))
        udp_states, rtde_samples = {}, []
        t0 = time.monotonic()
        k = 0
        started = False
        while time.monotonic() - t0 < 6 and not move.done.is_set():
            ctl.cycle(k * PERIOD)
            if arm.state is not None:
                udp_states[round(arm.state.sim_time, 6)] = list(arm.state.positions[:6])
                if not started:
                    ctl.start("robot_0", move, ctl.commanded("robot_0"))
                    started = True
            r = receivers[0]
            before = r.getTimestamp()  # read between two package updates, or read again
            q, pose, mode = r.getActualQ(), r.getActualTCPPose(), (r.getRobotMode(), r.getSafetyMode())
            if r.getTimestamp() == before:
                rtde_samples.append((round(before, 6), q, pose, mode, r.getRuntimeState()))
            k += 1
            time.sleep(max(0.0, t0 + k * PERIOD - time.monotonic()))
        assert move.success, move.message
        matched = [(udp_states[t], q, pose, mode, rs) for t, q, pose, mode, rs in rtde_samples if t in udp_states]
        moving = [m for m in matched if np.linalg.norm(np.array(m[0]) - HOMES[0]) > 0.01]
        assert len(moving) > 50, "only %d samples while the arm moved" % len(moving)
        for q_udp, q, pose, mode, runtime in matched:
            assert np.allclose(q, q_udp, atol=1e-6)  # the same arm, the same frame
            T = chain.fk(np.array(q))[0]            # the tool in the base frame, by the URDF
            assert np.allclose(pose[:3], T[:3, 3], atol=1e-6)
            rv = np.array(pose[3:])
            angle = np.linalg.norm(rv)
            c, s = math.cos(angle), math.sin(angle)
            kx = rv / angle if angle > 0 else np.zeros(3)
            K = np.array([[0, -kx[2], kx[1]], [kx[2], 0, -kx[0]], [-kx[1], kx[0], 0]])
            R = np.eye(3) + s * K + (1 - c) * K @ K
            assert np.allclose(R, T[:3, :3], atol=1e-6)
            assert mode == (7, 1)  # running, normal
        assert any(m[4] == 2 for m in moving)  # playing while commanded
        # the commands stop: the watchdog's protective stop, as RTDE reports it
        wait_for(lambda: receivers[0].getSafetyMode() == 3, what="the protective stop")
        assert receivers[0].getRuntimeState() == 4 and receivers[1].getSafetyMode() == 1
    finally:
        for r in receivers:
            r.disconnect()
        ctl.close()
    assert proc.poll() is None
    # the receivers and the fixture's probes (one or more per arm while it starts), each logged
    # coming and going, on its own arm
    wait_for(lambda: len(events(out, "rtde_client_gone")) == len(events(out, "rtde_client")),
             what="the clients' goings")
    for k in range(2):
        assert len([e for e in events(out, "rtde_client") if e["device"] == "robot_%d" % k]) >= 2


def test_digital_output_0_grasps_and_releases(tmp_path):
    needs_client()
    # a table under the first arm's tool, and a bracket produced on it
    with open(URDF) as f:
        tcp = Chain.from_urdf(f.read()).fk(np.array(HOMES[0]))[0][:3, 3] + [0, 0, 0.5]
    top = tcp[2] - 0.01
    extra = ("entities:\n  - {name: table, pose: {xyz: [%f, %f, %f]}, shapes: [{box: [0.2, 0.2, 0.1]}]}\n"
             % (tcp[0], tcp[1], top - 0.05))
    proc, out, _ = cell(tmp_path, extra)
    stop_group(proc)
    scene = (tmp_path / "cell.yaml").read_text() + (
        "  - {type: workpiece_producer, name: feed, pose: {xyz: [%f, %f, %f]}, "
        "params: {type: bracket, rate: 10, max_alive: 1}}\n" % (tcp[0], tcp[1], top + 0.001))
    (tmp_path / "cell.yaml").write_text(scene)
    proc = subprocess.Popen([EMULATOR_BIN, str(tmp_path / "cell.yaml"), "--no-ros", "--mode", "realtime",
                             "--duration", "60", "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        wait_for(lambda: os.path.exists(out / "events.jsonl") and events(out, "produced"), 20, "a bracket")
        time.sleep(0.5)  # it settles on the table
        wait_for(lambda: socket.create_connection((ADDRESSES[0], PORT), timeout=1).close() is None, 10, "RTDE")
        io = rtde_io.RTDEIOInterface(ADDRESSES[0])
        r = rtde_receive.RTDEReceiveInterface(ADDRESSES[0], -1.0, ["timestamp", "actual_digital_output_bits"])
        try:
            assert io.setStandardDigitalOut(0, True)
            wait_for(lambda: events(out, "grasp"), what="the grasp")
            assert events(out, "grasp")[0]["workpiece"] == "workpiece_%d" % events(out, "produced")[0]["workpiece"]
            wait_for(lambda: r.getActualDigitalOutputBits() & 1 == 1, what="digital output 0 on")
            assert io.setStandardDigitalOut(3, True)  # another output changes nothing of the gripper
            wait_for(lambda: r.getActualDigitalOutputBits() == 0b1001, what="digital output 3 on")
            assert io.setStandardDigitalOut(0, False)
            wait_for(lambda: events(out, "release"), what="the release")
            wait_for(lambda: r.getActualDigitalOutputBits() == 0b1000, what="digital output 0 off")
            assert len(events(out, "grasp")) == 1 and not events(out, "grasp_failed")
        finally:
            io.disconnect()
            r.disconnect()
    finally:
        stop_group(proc)


def test_the_handshake_and_unknown_variables(plant):
    needs_client()
    c = Raw(ADDRESSES[0])
    try:
        t, p = c.ask(ord("v"))
        assert t == ord("v") and struct.unpack(">IIII", p)[:2] == (5, 11)
        rid, types = c.outputs(["timestamp", "no_such_variable", "actual_q"], 125)
        assert rid == 0 and types == ["DOUBLE", "NOT_FOUND", "VECTOR6D"]
        t, p = c.ask(ord("I"), b"standard_digital_output_mask,nor_this")
        assert t == ord("I") and p[0] == 0 and p[1:].decode() == "UINT8,NOT_FOUND"
        rid, types = c.outputs(["timestamp"], 600)  # above what an e-Series controller sends
        assert rid == 0
        assert c.ask(ord("V"), struct.pack(">H", 3)) == (ord("V"), b"\x00")  # an unknown version
    finally:
        c.close()
    with pytest.raises(RuntimeError, match="no_such_variable"):
        rtde_receive.RTDEReceiveInterface(ADDRESSES[0], -1.0, ["timestamp", "no_such_variable"])


@pytest.mark.parametrize("frequency,spacing", [(50, 0.02), (500, PERIOD), (10, 0.1)])
def test_data_packages_at_the_recipes_frequency_in_sim_time(plant, frequency, spacing):
    c = Raw(ADDRESSES[1])
    try:
        rid, types = c.outputs(["timestamp", "actual_q"], frequency)
        assert rid == 1 and types == ["DOUBLE", "VECTOR6D"]
        assert c.ask(ord("S")) == (ord("S"), b"\x01")
        stamps = []
        while len(stamps) < 40 if frequency > 10 else len(stamps) < 12:
            t, p = c.recv()
            assert t == ord("U") and p[0] == rid and len(p) == 1 + 8 + 48
            stamps.append(struct.unpack(">d", p[1:9])[0])
            assert np.allclose(struct.unpack(">6d", p[9:]), HOMES[1], atol=1e-12)
        gaps = np.diff(stamps)
        # above the frame rate, once a frame; below, each package at the first frame past its time
        assert abs(np.mean(gaps) - spacing) < 0.1 * spacing, (frequency, np.mean(gaps))
        assert gaps.max() < spacing + PERIOD + 1e-9
        assert c.ask(ord("P")) == (ord("P"), b"\x01")
    finally:
        c.close()


def test_refused_inputs_leave_the_arm_and_the_emulator_running(plant):
    proc, out, _ = plant
    c, other = Raw(ADDRESSES[0]), Raw(ADDRESSES[0])
    try:
        t, p = c.ask(ord("I"), b"speed_slider_mask,speed_slider_fraction")
        assert t == ord("I") and p[0] == 1 and p[1:].decode() == "UINT32,DOUBLE"
        t, p = other.ask(ord("I"), b"speed_slider_fraction")
        assert p[0] == 0 and p[1:].decode() == "IN_USE"  # one writer per input, as on the real one
        rid, _ = c.outputs(["target_speed_fraction"], 125)
        assert c.ask(ord("S"))[1] == b"\x01"
        for bad, why in [(2.0, "outside its range"), (float("nan"), "outside its range")]:
            c.send(ord("U"), bytes([1]) + struct.pack(">Id", 1, bad))
            assert why in text_message(c.until(ord("M")))
        c.send(ord("U"), bytes([1]) + struct.pack(">I", 1))  # shorter than its recipe
        assert "shorter" in text_message(c.until(ord("M")))
        c.send(ord("U"), bytes([7]) + struct.pack(">Id", 1, 0.5))  # a recipe it never set up
        assert "recipe 7" in text_message(c.until(ord("M")))
        c.send(ord("U"), bytes([1]) + struct.pack(">Id", 1, 0.5))
        t0 = time.monotonic()
        while True:
            t, p = c.recv()
            if t == ord("U") and struct.unpack(">d", p[1:9])[0] == 0.5:
                break
            assert time.monotonic() - t0 < 5, "the slider never moved"
    finally:
        c.close()
        other.close()
    wait_for(lambda: len(events(out, "bad_command")) >= 5, what="the refusals' events")
    assert all(e["via"] == "rtde" for e in events(out, "bad_command"))
    assert proc.poll() is None


def test_garbage_and_half_packages_are_outlived(plant):
    proc, out, _ = plant
    seed = int(os.environ.get("RTDE_FUZZ_SEED", time.time_ns() % 100000))
    rnd = random.Random(seed)
    kinds = [ord(x) for x in "VvMUOISP"] + [0, 255, ord("Z")]
    for case in range(60):
        s = socket.create_connection((ADDRESSES[case % 2], PORT), timeout=5)
        try:
            for _ in range(rnd.randint(1, 6)):
                body = bytes(rnd.getrandbits(8) for _ in range(rnd.randint(0, 80)))
                how = rnd.random()
                if how < 0.5:  # a well-framed package of any type with any payload
                    s.sendall(struct.pack(">HB", 3 + len(body), rnd.choice(kinds)) + body)
                elif how < 0.7:  # a size below the header: not RTDE
                    s.sendall(struct.pack(">HB", rnd.randint(0, 2), rnd.choice(kinds)) + body)
                elif how < 0.85:  # half a package, then the client goes
                    s.sendall(struct.pack(">HB", 3 + len(body) + 10, rnd.choice(kinds)) + body)
                    break
                else:
                    s.sendall(body)
        except OSError:
            pass  # the server closed on a broken stream: that is its answer
        finally:
            s.close()
        assert proc.poll() is None, "seed %d case %d: the emulator stopped\n%s" % (seed, case, proc.stdout.read())
    # it still answers a proper client on both arms
    for a in ADDRESSES:
        c = Raw(a)
        rid, _ = c.outputs(["timestamp"], 125)
        assert rid == 1 and c.ask(ord("S"))[1] == b"\x01"
        assert c.recv()[0] == ord("U")
        c.close()
