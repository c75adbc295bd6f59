"""The robot controller's UDP protocol (plugins/robot/README.md): packet codec and a client.

All fields little-endian, both packets of fixed size. A command carries joint targets; the
robot answers each one with a state, sent at the end of the frame that applied it.
"""
import math
import socket
import struct

MAX_JOINTS = 8
VERSION = 1

COMMAND_MAGIC = 0x434D5245          # "ERMC" as bytes on the wire (little-endian u32)
STATE_MAGIC = 0x53525245            # "ERRS"

COMMAND = struct.Struct("<IHHII8d")                 # magic, version, joints, seq, flags, targets
STATE = struct.Struct("<IHHIIII d 8d 8d II")        # ... mode, flags, sim time, q, dq, counters
COMMAND_SIZE, STATE_SIZE = COMMAND.size, STATE.size  # 80 and 168

MODE_IDLE, MODE_RUNNING, MODE_PROTECTIVE_STOP = 0, 1, 2
MODE_NAMES = {0: "idle", 1: "running", 2: "protective stop"}
FLAG_CLAMPED = 1
# a state sequence this far behind the last one means the robot restarted, not a reordering
RESTART_GAP = 1000


def _padded(values):
    values = [float(v) for v in values]
    if len(values) > MAX_JOINTS:
        raise ValueError("at most %d joints, got %d" % (MAX_JOINTS, len(values)))
    return values + [0.0] * (MAX_JOINTS - len(values))


def encode_command(seq, targets, flags=0):
    return COMMAND.pack(COMMAND_MAGIC, VERSION, len(targets), seq, flags, *_padded(targets))


def decode_command(data):
    """The robot's side, for tests and tools: (seq, flags, targets) or ValueError."""
    if len(data) != COMMAND_SIZE:
        raise ValueError("command of %d bytes, expected %d" % (len(data), COMMAND_SIZE))
    magic, version, n, seq, flags, *targets = COMMAND.unpack(data)
    if magic != COMMAND_MAGIC or version != VERSION or n > MAX_JOINTS:
        raise ValueError("bad command header (magic %#x, version %d, %d joints)" % (magic, version, n))
    return seq, flags, targets[:n]


class RobotState:
    """One decoded state packet."""
    __slots__ = ("seq", "command_seq", "mode", "flags", "sim_time", "positions", "velocities",
                 "commands_dropped", "frames_clamped")

    def __init__(self, seq, command_seq, mode, flags, sim_time, positions, velocities,
                 commands_dropped, frames_clamped):
        self.seq, self.command_seq, self.mode, self.flags = seq, command_seq, mode, flags
        self.sim_time, self.positions, self.velocities = sim_time, positions, velocities
        self.commands_dropped, self.frames_clamped = commands_dropped, frames_clamped

    @property
    def clamped(self):
        return bool(self.flags & FLAG_CLAMPED)


def encode_state(state):
    """The robot's side, for tests and fake robots."""
    return STATE.pack(STATE_MAGIC, VERSION, len(state.positions), state.seq, state.command_seq, state.mode,
                      state.flags, state.sim_time, *_padded(state.positions), *_padded(state.velocities),
                      state.commands_dropped, state.frames_clamped)


def decode_state(data):
    if len(data) != STATE_SIZE:
        raise ValueError("state of %d bytes, expected %d" % (len(data), STATE_SIZE))
    f = STATE.unpack(data)
    magic, version, n = f[0], f[1], f[2]
    if magic != STATE_MAGIC or version != VERSION or n > MAX_JOINTS:
        raise ValueError("bad state header (magic %#x, version %d, %d joints)" % (magic, version, n))
    return RobotState(f[3], f[4], f[5], f[6], f[7], list(f[8:8 + n]), list(f[16:16 + n]), f[24], f[25])


def _finite(state):
    return math.isfinite(state.sim_time) and all(map(math.isfinite, state.positions)) \
        and all(map(math.isfinite, state.velocities))


class UdpRobot:
    """A non-blocking client of one robot: send a command per cycle, drain whatever came back,
    keep the newest state. Never blocks the control loop, never raises on a lost packet."""

    def __init__(self, host, port, joints):
        self.address = (host, int(port))
        self.joints = joints
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        # connect() filters replies to this robot's address and lets send() skip the lookup
        self.sock.connect(self.address)
        self.seq = 0
        self.state = None
        self._untaken = None  # the newest state poll() has not returned yet
        self.on_state = None  # called with every state kept (a benchmark times the answers)
        self.sent = self.received = self.bad = self.send_errors = self.stale = 0

    def send(self, targets):
        if len(targets) != self.joints:
            raise ValueError("%d targets for a %d-joint robot" % (len(targets), self.joints))
        self.seq = (self.seq + 1) & 0xFFFFFFFF
        try:
            self.sock.send(encode_command(self.seq, targets))
            self.sent += 1
        except OSError:
            # no listener yet (ICMP port unreachable) or a full buffer: the next cycle sends again
            self.send_errors += 1
        return self.seq

    def receive(self):
        """Read every waiting state; True when a newer one came. The cycle takes it with poll(),
        so the states read while waiting for the stream (stream_clock) still reach the cycle."""
        got = False
        while True:
            try:
                data = self.sock.recv(512)
            except (BlockingIOError, InterruptedError):
                break
            except ConnectionRefusedError:
                # an ICMP "port unreachable" for an earlier send: the robot is not listening (yet)
                self.send_errors += 1
                continue
            try:
                state = decode_state(data)
            except ValueError:
                self.bad += 1
                continue
            if len(state.positions) != self.joints or not _finite(state):
                self.bad += 1
                continue
            self.received += 1
            if self.state is not None and 0 < self.state.seq - state.seq < RESTART_GAP:
                self.stale += 1             # overtaken on the way: older than the state we have
                continue
            if self.state is not None and state.seq == self.state.seq:
                self.stale += 1
                continue
            self.state = self._untaken = state
            got = True
            if self.on_state is not None:
                self.on_state(state)
        return got

    def poll(self):
        """The newest state not taken yet (reading what waits first), or None if none came."""
        self.receive()
        newest, self._untaken = self._untaken, None
        return newest

    def answered(self):
        """Whether the robot has applied the last command sent."""
        return self.state is not None and self.state.command_seq == self.seq

    def streaming(self):
        """Whether the robot answers: it has applied the last command or the one before (a
        robot switched off, or one whose answers are lost, is not waited for)."""
        return self.state is not None and (self.seq - self.state.command_seq) & 0xFFFFFFFF <= 1

    def close(self):
        self.sock.close()
