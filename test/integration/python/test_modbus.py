"""The modbus_server against a client nobody here wrote (Debian's python3-pymodbus), and raw
sockets: every point of examples/plc_pnf read and written, refusals as Modbus exceptions,
garbage and half requests that change nothing, scene errors with their lines, and the example's
PLC program running the paper's PnF scenario over Modbus alone. The emulator binary runs
without ROS, in realtime (a PLC scans on the wall clock), on a free loopback port."""
import json
import os
import random
import socket
import struct
import subprocess
import sys
import time

import pytest
from pymodbus.client import ModbusTcpClient

from conftest import EMULATOR_BIN, ROOT, free_port, stop_group

EXAMPLE = os.path.join(ROOT, "examples", "plc_pnf")


def scene_on(tmp_path, port, text=None):
    text = text or open(os.path.join(EXAMPLE, "plc_pnf.yaml")).read()
    path = tmp_path / "plc_pnf.yaml"
    path.write_text(text.replace("port: 5020", "port: %d" % port))
    return path


def start(tmp_path, scene, rate=2.0, duration=60):
    out = tmp_path / "out"
    proc = subprocess.Popen([EMULATOR_BIN, str(scene), "--no-ros", "--mode", "realtime", "--rate-factor", str(rate),
                             "--duration", str(duration), "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    return proc, out


def events(out):
    return [json.loads(line) for line in open(out / "events.jsonl")]


def connect(port, proc):
    client = ModbusTcpClient("127.0.0.1", port=port)
    t0 = time.monotonic()
    while not client.connect():
        assert proc.poll() is None, proc.stdout.read()
        assert time.monotonic() - t0 < 20, "the server never listened"
        time.sleep(0.1)
    return client


@pytest.fixture
def plant(tmp_path):
    port = free_port()
    proc, out = start(tmp_path, scene_on(tmp_path, port))
    client = connect(port, proc)
    yield client, port, proc, out
    client.close()
    stop_group(proc)


def frames(n=3):
    time.sleep(n * 0.01 / 2.0 + 0.05)  # n frames at rate 2, and the server's turn


def test_every_point_reads_and_writes(plant):
    c, _, proc, out = plant
    assert c.read_discrete_inputs(0, 3, slave=1).bits[:3] == [False, False, False]  # beam out, none held, none seen
    assert c.read_coils(0, 2, slave=1).bits[:2] == [False, False]
    assert c.read_holding_registers(0, 1, slave=1).registers == [500]                  # 0.5 m/s in mm/s
    assert c.read_input_registers(0, 1, slave=1).registers == [500]
    assert not c.write_coil(0, True, slave=1).isError()
    frames()
    assert c.read_discrete_inputs(0, 1, slave=1).bits[0] is True                     # the beam went in
    assert c.read_coils(0, 1, slave=1).bits[0] is True                               # and block reads back
    assert not c.write_register(0, 250, slave=1).isError()
    frames()
    assert c.read_input_registers(0, 1, slave=1).registers == [250]
    # the first trolley reaches the beam: holding, then the sensor stays dark (it is ahead of it)
    t0 = time.monotonic()
    while not c.read_discrete_inputs(1, 1, slave=1).bits[0]:
        assert time.monotonic() - t0 < 20, "no trolley was ever held"
        time.sleep(0.05)
    assert proc.poll() is None
    stop_group(proc)
    log = events(out)
    assert any(e["event"] == "speed" and e["value"] == 0.25 for e in log)
    assert any(e["event"] == "unsubscribed" and e["blocked_by"] == "stop stop_1" for e in log)


def test_refusals_are_modbus_exceptions_and_bad_command_events(plant):
    c, _, proc, out = plant
    r = c.read_coils(2, 1, slave=1)                  # nothing mapped there
    assert r.isError() and r.exception_code == 2     # ILLEGAL DATA ADDRESS
    r = c.read_input_registers(0, 2, slave=1)        # one of the two is not mapped
    assert r.isError() and r.exception_code == 2
    r = c.write_register(0, 11000, slave=1)          # 11 m/s: the declaration's range is [0, 10]
    assert r.isError() and r.exception_code == 3     # ILLEGAL DATA VALUE
    r = c.write_register(0, 65535, slave=1)          # -0.001 m/s
    assert r.isError() and r.exception_code == 3
    r = c.write_coil(7, True, slave=1)
    assert r.isError() and r.exception_code == 2
    # the device's own check: release_one with the beam out is refused on the sim thread
    assert not c.write_coil(1, True, slave=1).isError()
    frames()
    assert c.read_input_registers(0, 1, slave=1).registers == [500]  # nothing refused changed anything
    stop_group(proc)
    bad = [e for e in events(out) if e["event"] == "bad_command"]
    assert [(e["device"], e["via"], e["point"]) for e in bad] == [("stop_1", "modbus", "release_one")], bad
    assert "beam is out" in bad[0]["error"]


def mbap(tid, pdu, unit=1, length=None):
    return struct.pack(">HHHB", tid, 0, len(pdu) + 1 if length is None else length, unit) + pdu


def answer(sock):
    """The server's reply (bytes), or None when it closed the connection."""
    sock.settimeout(2.0)
    try:
        head = sock.recv(7)
    except (socket.timeout, ConnectionResetError):
        return None
    if len(head) < 7:
        return None
    body = sock.recv(struct.unpack(">H", head[4:6])[0] - 1)
    return head + body


def test_garbage_and_half_requests_change_nothing(plant):
    # Property: random bytes, random well-framed requests of every function code, and requests
    # cut off mid-frame get an exception reply, a normal reply or a closed connection; never a
    # write that was not whole, and the server serves the next client as before.
    c, port, proc, out = plant
    rng = random.Random(4)
    for case in range(300):
        with socket.create_connection(("127.0.0.1", port), timeout=2) as s:
            kind = case % 3
            if kind == 0:
                sent = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 40)))
                s.sendall(sent)
            elif kind == 1:
                fn = rng.choice([1, 2, 3, 4, 5, 6, 7, 8, 15, 16, 17, 22, 23, 43, 0x80, rng.randrange(256)])
                pdu = bytes([fn]) + bytes(rng.randrange(256) for _ in range(rng.randrange(0, 12)))
                if fn in (5, 6, 15, 16):
                    pdu = bytes([fn]) + struct.pack(">H", rng.choice([3, 4, 9, 100, 65535])) + pdu[3:]
                sent = mbap(case, pdu)
                s.sendall(sent)
            else:  # a write to block, cut short, then the connection closed
                whole = mbap(case, struct.pack(">BHH", 5, 0, 0xFF00))
                s.sendall(whole[:rng.randrange(1, len(whole))])
                continue
            reply = answer(s)
            if reply is not None and len(reply) > 7:
                # an exception reply carries the request's function + 0x80 (in a byte), the
                # only normal replies possible here are reads
                fn = sent[7]
                assert reply[7] == (fn + 0x80) & 0xFF or (reply[7] == fn and fn in (1, 2, 3, 4)), (case, sent, reply)
    assert proc.poll() is None
    assert c.read_coils(0, 1, slave=1).bits[0] is False          # no half write got through
    assert c.read_discrete_inputs(0, 1, slave=1).bits[0] is False
    assert c.read_holding_registers(0, 1, slave=1).registers == [500]


def test_several_clients_at_once(plant):
    c, port, proc, _ = plant
    others = [connect(port, proc) for _ in range(4)]
    for k in range(20):
        for o in others + [c]:
            assert o.read_holding_registers(0, 1, slave=1).registers == [500]
    for o in others:
        o.close()


@pytest.mark.parametrize("edit, message", [
    (("{device: stop_1, point: beam_in, table: discrete_input, address: 0}",
      "{device: stop_1, point: beam_in, table: coil, address: 5}"),
     "points[2]: stop_1/beam_in: an 'out' point goes in a discrete_input, not a coil (the PLC only reads it)"),
    (("{device: stop_1, point: block, table: coil, address: 0}",
      "{device: stop_9, point: block, table: coil, address: 0}"),
     "points[0]: no device 'stop_9' in this scene"),
    (("{device: stop_1, point: block, table: coil, address: 0}",
      "{device: stop_1, point: open, table: coil, address: 0}"),
     "points[0]: device 'stop_1' (pnf_stop) has no IO point 'open'"),
    (("{device: pnf, point: speed, table: holding_register, address: 0}",
      "{device: pnf, point: speed, table: coil, address: 9}"),
     "points[5]: pnf/speed: a float point goes in a holding_register or an input_register, not a coil"),
    (("address: 1}", "address: 0}"), "points[1]: coil 0 is taken by points[0] (stop_1/block)"),
])
def test_scene_errors_name_the_entry_and_its_line(tmp_path, edit, message):
    text = open(os.path.join(EXAMPLE, "plc_pnf.yaml")).read()
    assert edit[0] in text
    bad = text.replace(edit[0], edit[1], 1)
    line = text[:text.index(edit[0])].count("\n") + 1
    r = subprocess.run([EMULATOR_BIN, str(scene_on(tmp_path, free_port(), bad)), "--no-ros", "--duration", "1"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert "plc_pnf.yaml:%d: device 'plc_io': %s" % (line, message) in r.stderr, r.stderr


def test_a_port_in_use_is_a_clear_error(tmp_path):
    holder = socket.socket()
    holder.bind(("127.0.0.1", 0))
    holder.listen()
    try:
        r = subprocess.run([EMULATOR_BIN, str(scene_on(tmp_path, holder.getsockname()[1])), "--no-ros",
                            "--duration", "1"], capture_output=True, text=True, timeout=60)
    finally:
        holder.close()
    assert r.returncode == 2, r.stderr
    assert "device 'plc_io': parameter 'port': cannot listen on 127.0.0.1:" in r.stderr, r.stderr
    assert "Address already in use" in r.stderr


def test_the_plc_program_runs_the_pnf_scenario_over_modbus_alone(tmp_path):
    port = free_port()
    proc, out = start(tmp_path, scene_on(tmp_path, port), rate=2.0, duration=120)
    try:
        plc = subprocess.run([sys.executable, os.path.join(EXAMPLE, "plc.py"), "--port", str(port), "--timeout", "60"],
                             capture_output=True, text=True, timeout=120)
    finally:
        stop_group(proc)
    assert plc.returncode == 0, plc.stdout + plc.stderr
    assert "(15-16) second trolley held" in plc.stdout
    line = [(e["event"], e.get("trolley"), e.get("blocked_by", e.get("was_blocked_by")))
            for e in events(out) if e["device"] == "pnf" and e["event"] in ("unsubscribed", "resubscribed")]
    assert line[:5] == [("unsubscribed", "t1", "stop stop_1"), ("unsubscribed", "t2", "trolley t1"),
                        ("resubscribed", "t1", "stop stop_1"), ("resubscribed", "t2", "trolley t1"),
                        ("unsubscribed", "t2", "stop stop_1")], line
    assert len([e for e in events(out) if e["event"] == "release_one"]) == 1
