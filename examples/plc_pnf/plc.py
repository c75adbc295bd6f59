#!/usr/bin/python3
"""A PLC program for the power-and-free stop of plc_pnf.yaml, over Modbus TCP only (no ROS):
the paper's 16-step scenario of two trolleys at a stop (section 5.1.1), as a scan cycle.

Every 10 ms of wall time, as a PLC's task does: read the inputs (discrete inputs), run the logic
(a step sequence), write the outputs (coils), always, every scan. It knows the plant only by its
IO map, so it would run unchanged against a real line wired the same way.

    examples/plc_pnf/plc.py [--host 127.0.0.1] [--port 5020] [--timeout 60]

Prints each step as it is reached, and exits 0 when the sequence is done (1 on a timeout).
"""
import argparse
import sys
import time

from pymodbus.client import ModbusTcpClient

# the IO map (plc_pnf.yaml's modbus_server points)
COIL_BLOCK, COIL_RELEASE = 0, 1
DI_BEAM_IN, DI_HOLDING, DI_PRESENCE = 0, 1, 2
SCAN = 0.010          # s of wall time
QUEUE_TIME = 3.0      # s: how long the held trolley waits, so that the second queues behind it
PULSE_SCANS = 5       # the release output stays on this many scans (a rising edge is what counts)


class StopSequence:
    """The logic: one step at a time, each waiting for its condition on the inputs."""

    def __init__(self):
        self.step = "block"
        self.block = self.release = False
        self.since = None
        self.pulse = 0
        self.seen_presence = False
        self.log = []

    def enter(self, step, now, note):
        self.log.append((now, step, note))
        print("%7.2f s  %-16s %s" % (now, step, note), flush=True)
        self.step, self.since = step, now

    def scan(self, now, beam_in, holding, presence):
        s = self.step
        if s == "block":                                   # (1) order the stop into blocking
            self.block = True
            self.enter("wait_beam", now, "(1) block ordered")
        elif s == "wait_beam" and beam_in:                 # (2) the beam is in
            self.enter("wait_first", now, "(2) beam in")
        elif s == "wait_first" and holding:                # (3-4) the first trolley is held
            self.enter("queue", now, "(3-4) first trolley held")
        elif s == "queue" and now - self.since >= QUEUE_TIME:  # (5-6) the second queues behind it
            self.release, self.pulse = True, PULSE_SCANS   # (7) release one
            self.enter("wait_out", now, "(5-7) second queued; release one")
        elif s == "wait_out" and not beam_in:              # (8) the beam retracts
            self.enter("wait_past", now, "(8) beam out, the first trolley goes")
        elif s == "wait_past":                             # (9-13) the sensor sees it pass
            self.seen_presence |= presence
            if self.seen_presence and not presence:
                self.enter("wait_beam_again", now, "(9-13) the first trolley is past the sensor")
        elif s == "wait_beam_again" and beam_in:           # (14) the beam is in again
            self.enter("wait_second", now, "(14) beam in again")
        elif s == "wait_second" and holding:               # (15-16) the second trolley is held
            self.enter("done", now, "(15-16) second trolley held")
        if self.pulse > 0:
            self.pulse -= 1
            self.release = self.pulse > 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=5020)
    ap.add_argument("--timeout", type=float, default=60.0, help="s of wall time for the whole sequence")
    a = ap.parse_args()
    client = ModbusTcpClient(a.host, port=a.port)
    t0 = time.monotonic()
    while not client.connect():
        if time.monotonic() - t0 > 10:
            sys.exit("plc: cannot connect to %s:%d" % (a.host, a.port))
        time.sleep(0.2)
    logic = StopSequence()
    next_scan = time.monotonic()
    while logic.step != "done":
        now = time.monotonic() - t0
        if now > a.timeout:
            print("plc: timed out in step %s" % logic.step, file=sys.stderr)
            sys.exit(1)
        inputs = client.read_discrete_inputs(DI_BEAM_IN, 3, slave=1)
        if inputs.isError():
            sys.exit("plc: reading the inputs failed: %s" % inputs)
        logic.scan(now, *inputs.bits[:3])
        out = client.write_coils(COIL_BLOCK, [logic.block, logic.release], slave=1)
        if out.isError():
            sys.exit("plc: writing the outputs failed: %s" % out)
        next_scan += SCAN
        time.sleep(max(0.0, next_scan - time.monotonic()))
    client.close()
    print("plc: the sequence is done in %.2f s" % (time.monotonic() - t0))


if __name__ == "__main__":
    main()
