#!/usr/bin/python3
"""What a PLC reading the plant over Modbus costs the frame: N presence sensors (1,000 by
default) mapped to discrete inputs, the emulator in realtime at 100 Hz (as a PLC meets a
plant), three ways: no server; a server nobody reads; a server read by a pymodbus client at
100 Hz of wall time, all N points in one request each scan. Per way, the frame's wall time
(median, p99, max) and CPU time from perf.csv, the best of three runs by mean (the ways taking turns); the client's
request round trip (p50, p99). The target (issue 18): reading 1,000 points at 100 Hz adds less
than 5 % to the frame time. Besides the frame times (which on a shared machine vary more from
run to run than that), the server times its own part of each frame (`exchange_ms_mean`, from its
`served` event), and `exchange_share` is that against the rest of the frame.

Frame times on a shared machine vary by 20 % from run to run, more than the target. So
`--instructions` also counts what serving costs the sim thread in instructions, which do not
vary: callgrind runs the scene in free mode for 200 and 700 frames, with and without the server
(no client), and the difference of the differences is per frame (modbus_instructions.csv).

  test/bench/bench_modbus.py [--points 1000] [--seconds 10] [--runs 3] [--out bench_out] [--smoke]
                             [--instructions]

Writes modbus.csv, modbus_client.csv and modbus.png; every run's stderr in modbus_logs/.
"""
import argparse
import csv
import json
import os
import re
import subprocess
import threading
import time

import matplotlib.pyplot as plt
from pymodbus.client import ModbusTcpClient
from pymodbus.exceptions import ConnectionException

from benchlib import DEVEL_BIN, best_of, free_port, percentile, stop_group, write_csv

EMULATOR = os.path.join(DEVEL_BIN, "emulator", "emulator")
WAYS = ("no server", "server, no client", "client at 100 Hz")


def scene(n, port, with_server, path):
    side = 40
    with open(path, "w") as f:
        f.write("scene: {name: modbus_bench, frame_rate: 100, substeps: 1}\ndevices:\n")
        for i in range(n):
            f.write("  - {type: presence_sensor, name: s%d, pose: {xyz: [%.1f, %.1f, 0.5]}}\n"
                    % (i, (i % side) * 0.5, (i // side) * 0.5))
        if with_server:
            f.write("  - type: modbus_server\n    name: plc_io\n    params:\n      port: %d\n      points:\n" % port)
            for i in range(n):
                f.write("        - {device: s%d, point: presence, table: discrete_input, address: %d}\n" % (i, i))


def client_loop(port, n, stop, latencies):
    c = ModbusTcpClient("127.0.0.1", port=port)
    t0 = time.monotonic()
    while not c.connect():
        if stop.is_set() or time.monotonic() - t0 > 20:
            return
        time.sleep(0.1)
    next_scan = time.monotonic()
    while not stop.is_set():
        t = time.monotonic()
        left = n
        while left > 0:  # at most 2000 bits a request
            try:
                r = c.read_discrete_inputs(n - left, min(left, 2000), slave=1)
            except ConnectionException:
                return  # the emulator's run is over
            if r.isError():
                raise RuntimeError("the server refused a read: %s" % r)
            left -= 2000
        latencies.append((time.monotonic() - t) * 1e3)
        next_scan += 0.01
        time.sleep(max(0.0, next_scan - time.monotonic()))
    c.close()


def frames(perf):
    with open(perf) as f:
        rows = list(csv.DictReader(f))[10:]  # past the start
    return [float(r["frame_wall_ms"]) for r in rows], [float(r["frame_cpu_ms"]) for r in rows]


def run_once(way, n, seconds, out, k):
    port = free_port()
    path = os.path.join(out, "modbus_%d.yaml" % n)
    scene(n, port, way != WAYS[0], path)
    run_dir = os.path.join(out, "modbus_runs", "%s_%d" % (way.replace(" ", "_").replace(",", ""), k))
    os.makedirs(os.path.join(out, "modbus_logs"), exist_ok=True)
    log = open(os.path.join(out, "modbus_logs", os.path.basename(run_dir) + ".stderr"), "w")
    p = subprocess.Popen([EMULATOR, path, "--no-ros", "--mode", "realtime", "--duration", str(seconds),
                          "--out", run_dir], stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    stop, latencies = threading.Event(), []
    th = None
    if way == WAYS[2]:
        th = threading.Thread(target=client_loop, args=(port, n, stop, latencies), daemon=True)
        th.start()
    try:
        p.wait(seconds * 3 + 60)
    finally:
        stop.set()
        stop_group(p)
        if th:
            th.join(5)
    if p.returncode != 0:
        raise RuntimeError("the emulator failed (%s): see %s" % (p.returncode, log.name))
    wall, cpu = frames(os.path.join(run_dir, "perf.csv"))
    served = [json.loads(line) for line in open(os.path.join(run_dir, "events.jsonl")) if '"served"' in line]
    return wall, cpu, latencies, served[0]["exchange_us_mean"] if served else 0.0


def instructions(n, out):
    """Instructions a frame, without and with the server, by callgrind (no client: the server's
    thread sleeps in select(); what it costs the frame is the sim thread's exchange and the
    core's refresh of every served point)."""
    rows = []
    for way in WAYS[:2]:
        path = os.path.join(out, "modbus_cg_%d.yaml" % n)
        scene(n, free_port(), way != WAYS[0], path)
        total = {}
        for frames in (200, 700):
            log = os.path.join(out, "modbus_logs", "callgrind_%s_%d.stderr" % (way.split(",")[0].replace(" ", "_"),
                                                                               frames))
            with open(log, "w") as f:
                subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", EMULATOR, path,
                                "--no-ros", "--mode", "free", "--duration", str(frames / 100), "--out",
                                os.path.join(out, "modbus_runs", "callgrind")], stdout=f, stderr=subprocess.STDOUT,
                               check=True, timeout=1800)
            total[frames] = int(re.search(r"Collected : (\d+)", open(log).read()).group(1))
        rows.append({"way": way, "points": n, "instructions_per_frame": round((total[700] - total[200]) / 500)})
    rows[1]["per_point"] = round((rows[1]["instructions_per_frame"] - rows[0]["instructions_per_frame"]) / n, 1)
    rows[1]["vs_no_server"] = round(rows[1]["instructions_per_frame"] / rows[0]["instructions_per_frame"], 3)
    rows[0]["per_point"], rows[0]["vs_no_server"] = 0, 1.0
    write_csv(os.path.join(out, "modbus_instructions.csv"), rows)
    for r in rows:
        print(r, flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1000)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default="bench_out")
    ap.add_argument("--smoke", action="store_true", help="100 points, 2 s, one run each")
    ap.add_argument("--instructions", action="store_true", help="also count the instructions a frame (callgrind)")
    a = ap.parse_args()
    if a.smoke:
        a.points, a.seconds, a.runs = 100, 2.0, 1
    os.makedirs(a.out, exist_ok=True)
    rows, client_rows = [], []
    best = best_of(a.runs, WAYS, lambda way, k: run_once(way, a.points, a.seconds, a.out, k))
    for way in WAYS:
        _, wall, cpu, lat, exchange = best[way]
        rows.append({"way": way, "points": a.points, "frames": len(wall),
                     "frame_ms_p50": round(percentile(wall, 0.5), 4), "frame_ms_mean": round(sum(wall) / len(wall), 4),
                     "frame_ms_p99": round(percentile(wall, 0.99), 4), "frame_ms_max": round(max(wall), 4),
                     "cpu_ms_mean": round(sum(cpu) / len(cpu), 4),
                     # the server device's own part of each frame, timed inside it
                     "exchange_ms_mean": round(exchange / 1e3, 4)})
        if lat:
            client_rows.append({"points": a.points, "requests": len(lat),
                                "round_trip_ms_p50": round(percentile(lat, 0.5), 3),
                                "round_trip_ms_p99": round(percentile(lat, 0.99), 3)})
        print(rows[-1], flush=True)
    base = rows[0]["frame_ms_mean"]
    for r in rows:
        r["vs_no_server"] = round(r["frame_ms_mean"] / base, 3)
        # the same, by the server's own timing: immune to how loaded the machine was in each run
        r["exchange_share"] = round(r["exchange_ms_mean"] / max(r["frame_ms_mean"] - r["exchange_ms_mean"], 1e-9), 4)
    write_csv(os.path.join(a.out, "modbus.csv"), rows)
    if client_rows:
        write_csv(os.path.join(a.out, "modbus_client.csv"), client_rows)
        print(client_rows[-1])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.bar([r["way"] for r in rows], [r["frame_ms_mean"] for r in rows], color=["grey", "tab:blue", "tab:orange"])
    for i, r in enumerate(rows):
        ax.text(i, r["frame_ms_mean"], "%.3f ms\n(x%.3f)" % (r["frame_ms_mean"], r["vs_no_server"]), ha="center",
                va="bottom")
    ax.set_ylabel("frame wall time, mean (ms)")
    ax.set_title("%d points as discrete inputs, realtime at 100 Hz (best of %d)" % (a.points, a.runs))
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "modbus.png"), dpi=110)
    print("wrote modbus.csv, modbus.png in %s" % a.out)
    if a.instructions:
        instructions(a.points, a.out)


if __name__ == "__main__":
    main()
