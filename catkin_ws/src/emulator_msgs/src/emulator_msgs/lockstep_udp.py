"""Lockstep over UDP, the client's end (the emulator's is include/emulator/lockstep_udp.hpp).

A free-mode emulator names its endpoint in /emulator/lockstep_udp ("host:port"). A client acks
each cycle in one datagram and is told in one datagram when its next cycle is due, with no ROS
topic on the path: on /lockstep a cycle was a round trip of /clock and the ack through rospy.

    ack, client -> emulator, 96 bytes: "ELSA", version 1, flags (bit 0 leaving), done, period,
        wake_in (f64 each), the client's name (64 bytes, NUL-padded)
    due, emulator -> client, 16 bytes: "ELSD", version 1, flags, the frame's sim time (f64); flags
        bit 0 "here": no due, the answer to the client's first ack, and every half second of
        wall time (an endpoint silent for 2 s is not reached, or gone)
"""
import math
import select
import socket
import struct
import time

ACK = struct.Struct("<IHHddd64s")
DUE = struct.Struct("<IHHd")
ACK_MAGIC, DUE_MAGIC, VERSION, FLAG_LEAVING, FLAG_HERE = 0x41534C45, 0x44534C45, 1, 1, 1


def encode_ack(name, done, period, wake_in=0.0, leaving=False):
    raw = name.encode("ascii")
    if not 0 < len(raw) < 64:
        raise ValueError("a lockstep client's name is 1 to 63 characters, got %r" % name)
    return ACK.pack(ACK_MAGIC, VERSION, FLAG_LEAVING if leaving else 0, float(done), float(period), float(wake_in),
                    raw)


def decode_due(data):
    """(sim time, flags) of a due, or None for anything else."""
    if len(data) != DUE.size:
        return None
    magic, version, flags, t = DUE.unpack(data)
    return (t, flags) if magic == DUE_MAGIC and version == VERSION and math.isfinite(t) else None


def parse_endpoint(text):
    """("host", port) from "host:port"; ValueError naming what is wrong."""
    host, sep, port = str(text).rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError("/emulator/lockstep_udp is '%s', not host:port" % text)
    return host, int(port)


class UdpLockstep:
    """One client's socket to the emulator's endpoint."""

    def __init__(self, name, endpoint):
        self.name, self.endpoint = name, endpoint
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.connect(endpoint)  # replies from the endpoint only; send() skips the lookup
        self.sock.setblocking(False)
        self.quiet_since = None     # monotonic time since which the endpoint said nothing
        self.dues = 0
        self.last_due = None

    def ack(self, done, period, wake_in=0.0):
        if self.quiet_since is None:
            self.quiet_since = time.monotonic()  # its silence counts from the first ack
        self._send(encode_ack(self.name, done, period, wake_in))

    def silent_for(self):
        """Wall seconds the endpoint has said nothing since the first ack or its last word."""
        return 0.0 if self.quiet_since is None else time.monotonic() - self.quiet_since

    def leave(self):
        self._send(encode_ack(self.name, 0.0, 0.0, leaving=True))
        # the endpoint forgets a client that left and says nothing to it until it acks again (it
        # answers that first ack): the silence counts from then, not across the time away
        self.quiet_since = None

    def _send(self, data):
        try:
            self.sock.send(data)
        except OSError:
            pass  # ICMP unreachable for an earlier datagram (no emulator there now): it drops us when silent

    def take(self):
        """The newest due waiting (reading all of them), or None."""
        newest = None
        while True:
            try:
                due = decode_due(self.sock.recv(64))
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                continue  # an ICMP error queued on the socket
            if due is None:
                continue
            self.quiet_since = time.monotonic()
            t, flags = due
            if not flags & FLAG_HERE:
                self.dues += 1
                newest = t if newest is None else max(newest, t)
        if newest is not None:
            self.last_due = newest
        return newest

    def wait(self, timeout):
        """Waits up to `timeout` s of wall time for a due; its sim time, or None."""
        end = time.monotonic() + timeout
        while True:
            t = self.take()
            if t is not None:
                return t
            rest = end - time.monotonic()
            if rest <= 0 or not select.select([self.sock], [], [], rest)[0]:
                return None

    def close(self):
        self.sock.close()
