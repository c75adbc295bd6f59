"""motion_control.udp_robot: the packets exactly as plugins/robot/README.md lays them out, and
the client against a raw socket peer on loopback (reordered and malformed states, which the
real robot never sends; the controller against the real emulated robot is in
test/integration/python/test_motion_with_emulator.py)."""
import socket
import struct
import time

import pytest

from motion_control import udp_robot as u


def test_packet_sizes():
    assert u.COMMAND_SIZE == 80 and len(u.encode_command(1, [0.0] * 6)) == 80
    assert u.STATE_SIZE == 168


def test_command_field_offsets():
    data = u.encode_command(0x01020304, [0.5, -1.25, 2.0, 0.0, 3.0, -0.125])
    assert data[0:4] == b"ERMC"                                         # magic, bytes 45 52 4d 43
    assert struct.unpack_from("<I", data, 0)[0] == 0x434D5245
    assert struct.unpack_from("<H", data, 4)[0] == 1                    # version
    assert struct.unpack_from("<H", data, 6)[0] == 6                    # joint count
    assert struct.unpack_from("<I", data, 8)[0] == 0x01020304           # sequence
    assert struct.unpack_from("<I", data, 12)[0] == 0                   # flags
    assert struct.unpack_from("<8d", data, 16) == (0.5, -1.25, 2.0, 0.0, 3.0, -0.125, 0.0, 0.0)


def test_command_round_trip_and_rejects():
    seq, flags, targets = u.decode_command(u.encode_command(7, [1.0, 2.0, 3.0]))
    assert (seq, flags, targets) == (7, 0, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError):
        u.decode_command(u.encode_command(7, [1.0])[:-1])
    with pytest.raises(ValueError):
        u.encode_command(1, [0.0] * 9)


def state_bytes():
    """A state packet built by hand from the README's table, not with the codec under test."""
    b = bytearray(168)
    struct.pack_into("<I", b, 0, 0x53525245)
    struct.pack_into("<HH", b, 4, 1, 6)
    struct.pack_into("<III", b, 8, 41, 40, 2)          # state seq, last command, mode
    struct.pack_into("<I", b, 20, 1)                   # flags: clamped
    struct.pack_into("<d", b, 24, 12.5)                # sim time
    struct.pack_into("<6d", b, 32, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    struct.pack_into("<6d", b, 96, -1, -2, -3, -4, -5, -6)
    struct.pack_into("<II", b, 160, 3, 9)              # commands dropped, frames clamped
    return bytes(b)


def test_state_field_offsets():
    s = u.decode_state(state_bytes())
    assert state_bytes()[0:4] == b"ERRS"
    assert (s.seq, s.command_seq, s.mode, s.flags, s.clamped) == (41, 40, 2, 1, True)
    assert s.sim_time == 12.5
    assert s.positions == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    assert s.velocities == [-1, -2, -3, -4, -5, -6]
    assert (s.commands_dropped, s.frames_clamped) == (3, 9)


def test_state_round_trip_and_rejects():
    s = u.decode_state(state_bytes())
    assert u.encode_state(s) == state_bytes()
    with pytest.raises(ValueError, match="168"):
        u.decode_state(state_bytes()[:100])
    bad = bytearray(state_bytes())
    bad[0] = 0
    with pytest.raises(ValueError, match="magic"):
        u.decode_state(bytes(bad))


def test_client_against_a_hostile_peer():
    # a raw socket plays the robot here, because the real one never reorders or garbles states
    robot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    robot.bind(("127.0.0.1", 0))
    robot.settimeout(2.0)
    client = u.UdpRobot("127.0.0.1", robot.getsockname()[1], 6)
    assert client.poll() is None                              # nothing yet, and no blocking
    states = []
    for k in range(3):
        seq = client.send([0.1 * k] * 6)
        data, addr = robot.recvfrom(512)
        cseq, _, targets = u.decode_command(data)
        assert cseq == seq == k + 1 and targets == [0.1 * k] * 6
        states.append((u.RobotState(100 + k, cseq, 1, 0, 0.008 * k, targets, [0.0] * 6, 0, 0), addr))
    # answers arrive out of order, with a malformed one in between: the newest one wins
    robot.sendto(u.encode_state(states[2][0]), states[2][1])
    robot.sendto(b"garbage", states[0][1])
    robot.sendto(u.encode_state(states[0][0]), states[0][1])
    deadline = time.time() + 2.0
    while client.received + client.bad < 3 and time.time() < deadline:
        client.poll()
        time.sleep(0.001)
    assert client.state.seq == 102 and client.state.command_seq == 3
    assert (client.sent, client.received, client.bad, client.stale) == (3, 2, 1, 1)
    client.close()
    robot.close()


def test_client_survives_no_listener():
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()                                             # nobody listens there now
    client = u.UdpRobot("127.0.0.1", port, 6)
    for _ in range(5):
        client.send([0.0] * 6)
        client.poll()
    assert client.state is None and client.sent + client.send_errors >= 5
    client.close()


def wait_for(pred, timeout=2.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if pred():
            return True
        time.sleep(0.001)
    return False


def test_states_read_while_waiting_still_reach_the_cycle_and_say_who_answered():
    # the stream clock reads states as they come (receive), the cycle takes the newest (poll):
    # a state read early must not be lost to the cycle's lag checks
    robot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    robot.bind(("127.0.0.1", 0))
    robot.settimeout(2.0)
    client = u.UdpRobot("127.0.0.1", robot.getsockname()[1], 6)
    assert not client.answered() and not client.streaming()   # nothing heard: not waited for

    def answer(cseq, state_seq):
        data, addr = robot.recvfrom(512)
        robot.sendto(u.encode_state(u.RobotState(state_seq, cseq, 1, 0, 0.0, [0.0] * 6, [0.0] * 6, 0, 0)), addr)

    client.send([0.0] * 6)
    answer(1, 10)
    assert wait_for(client.receive)
    assert client.answered() and client.streaming()
    assert client.poll().seq == 10 and client.poll() is None  # taken once
    client.send([0.0] * 6)                                   # seq 2, not answered yet
    assert not client.answered() and client.streaming()      # behind by one: still waited for
    robot.recvfrom(512)                                      # seq 2 lost on the way back
    client.send([0.0] * 6)                                   # seq 3
    assert not client.streaming()                            # two behind: not waited for
    answer(3, 11)
    assert wait_for(client.receive)
    assert client.answered() and client.streaming() and client.poll().seq == 11
    client.close()
    robot.close()
