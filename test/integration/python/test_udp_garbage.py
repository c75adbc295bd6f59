"""The robot's UDP port under garbage at full speed: random datagrams of 0 to 2000 bytes with
valid commands between them, from a real socket on loopback to the emulator binary (no ROS,
realtime). The arm keeps following the valid commands, the emulator answers and runs on, and
every datagram that was not applied is counted: refused, overrun or lost in the kernel."""
import os
import random
import socket
import subprocess
import time

import pytest

from conftest import EMULATOR_BIN, MODELS, free_port
from motion_control import udp_robot as u

# The two floods take turns (pytest-xdist runs tests two at a time): side by side, each came
# short of its count now and then (the burst 10,072 of 15,000, the garbage 3,966 of 4,059), on
# the day before's binary too; alone, or beside busy loops, never. Where the rest went is not
# known yet: the failure message says what the kernel counted meanwhile.
pytestmark = pytest.mark.xdist_group("udp_flood")

URDF = os.path.join(MODELS, "robots", "arm5_finger_gripper.urdf")
SEED = int(os.environ.get("FUZZ_SEED", "14"))


@pytest.fixture
def arm(tmp_path):
    for _attempt in range(3):  # the port may be taken between here and the emulator's bind
        port = free_port(udp=True)
        scene = tmp_path / "arm.yaml"
        scene.write_text("scene: {frame_rate: 125, substeps: 2}\ndevices:\n"
                         "  - {type: robot, name: arm, params: {urdf: %s, udp_port: %d, watchdog_timeout: 5}}\n"
                         % (URDF, port))
        emu = subprocess.Popen([EMULATOR_BIN, str(scene), "--no-ros", "--mode", "realtime", "--duration", "60",
                                "--out", str(tmp_path / "out")], stderr=subprocess.PIPE, text=True)
        time.sleep(0.7)
        if emu.poll() is None:
            break
        err = emu.stderr.read()
        assert "cannot bind UDP" in err, err
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(2.0)
    yield emu, sock, port
    sock.close()
    if emu.poll() is None:
        emu.terminate()
        emu.wait(10)


def latest_state(sock, settle=0.0, wait=True):
    """The newest state packet waiting (after `settle` s), or the next within the timeout. The
    replies must be read as they come: a full receive buffer keeps the oldest, drops the newest."""
    time.sleep(settle)
    state = None
    sock.setblocking(False)
    try:
        while True:
            state = u.decode_state(sock.recv(4096))
    except BlockingIOError:
        pass
    finally:
        sock.settimeout(2.0)
    if state is None and wait:
        state = u.decode_state(sock.recv(4096))
    return state


def ask(sock, to, seq, target):
    """The state after one more command: what is waiting is old (a full buffer kept the oldest)."""
    latest_state(sock, wait=False)
    sock.sendto(u.encode_command(seq, [target, 0, 0, 0, 0, 0]), to)
    return latest_state(sock, settle=0.15)


def test_garbage_at_full_speed_with_commands_between(arm):
    emu, sock, port = arm
    rng = random.Random(SEED)
    to = ("127.0.0.1", port)
    seq = 0
    sent_valid = garbage = 0
    target = 0.0
    t_end = time.monotonic() + 3.0
    while time.monotonic() < t_end:
        for _ in range(50):  # a burst of garbage ...
            size = rng.randint(0, 2000)
            sock.sendto(bytes(rng.getrandbits(8) for _ in range(size)), to)
            garbage += 1
        seq += 1  # ... and a valid command, slowly turning joint 0
        target = min(target + 0.002, 0.5)
        sock.sendto(u.encode_command(seq, [target, 0, 0, 0, 0, 0]), to)
        sent_valid += 1
        latest_state(sock, wait=False)  # read the replies as a client does
        time.sleep(0.004)
    assert emu.poll() is None, "the emulator stopped: %s" % emu.stderr.read()
    # then a few clean commands: the arm answers and is where the last of them put it
    for _ in range(30):
        seq += 1
        sock.sendto(u.encode_command(seq, [target, 0, 0, 0, 0, 0]), to)
        latest_state(sock, wait=False)
        time.sleep(0.008)
    seq += 1
    state = ask(sock, to, seq, target)
    assert state.positions[0] == pytest.approx(target, abs=1e-3), state.positions[:6]
    assert state.command_seq == seq or state.command_seq >= seq - 3
    # every datagram is accounted for: applied, or counted as not applied (never more than sent)
    assert state.commands_dropped >= garbage * 0.99, (state.commands_dropped, garbage)
    assert state.commands_dropped <= garbage + sent_valid + 30
    assert emu.poll() is None
    emu.terminate()
    assert emu.wait(10) == 0


def kernel_udp_counters():
    """The kernel's UDP counters (/proc/net/snmp) and the backlog drops of every CPU
    (/proc/net/softnet_stat, second column)."""
    with open("/proc/net/snmp") as f:
        rows = [line.split() for line in f if line.startswith("Udp:")]
    out = {k: int(v) for k, v in zip(rows[0][1:], rows[1][1:])}
    with open("/proc/net/softnet_stat") as f:
        out["softnet_dropped"] = sum(int(line.split()[1], 16) for line in f)
    return out


def test_a_burst_the_kernel_cannot_hold_is_counted(arm):
    emu, sock, port = arm
    to = ("127.0.0.1", port)
    # a burst far bigger than the socket's buffer, faster than a frame: the kernel drops most
    n = 20000
    kernel_before = kernel_udp_counters()
    t0 = time.monotonic()
    for i in range(n):
        sock.sendto(u.encode_command(i + 1, [0.1, 0, 0, 0, 0, 0]), to)
    burst_s = time.monotonic() - t0
    time.sleep(0.3)
    state = ask(sock, to, n + 1, 0.1)
    applied = state.command_seq
    # the arm applies 125 a second; the rest were refused, overrun or lost in the kernel, and are
    # counted (without the kernel's count, what the socket's buffer held between two frames was
    # all that could be counted: a few thousand of the 20,000). The kernel's own counters go in
    # the message, to tell where the rest went if it comes short again (see pytestmark).
    kernel = {k: v - kernel_before[k] for k, v in kernel_udp_counters().items()}
    assert state.commands_dropped >= 0.75 * n, "%d counted, %d applied, burst %.2f s, kernel %s" % (
        state.commands_dropped, applied, burst_s, kernel)
    assert state.commands_dropped <= n
    assert emu.poll() is None
