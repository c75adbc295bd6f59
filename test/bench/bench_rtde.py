#!/usr/bin/python3
"""What RTDE clients cost the emulator: N arms (1 and 10 by default) in realtime at 500 Hz
frames (an e-Series controller's rate), three ways: no RTDE; RTDE on, nobody connected; every
arm read by a ur_rtde RTDEReceiveInterface with its full default recipe (about 60 variables)
at 500 Hz. Per way and count: the frame's wall time (mean, p99, max) and CPU from perf.csv, the
emulator process's whole CPU (the RTDE threads included, from wait4), and the sim time the
clients saw go by (that they were reading all along). Best of three runs by mean frame time,
the ways taking turns.

  test/bench/bench_rtde.py [--arms 1,10] [--seconds 10] [--runs 3] [--out bench_out] [--smoke]

Writes rtde.csv and rtde.png; every run's stderr in rtde_logs/. Needs ur_rtde in the test venv
(scripts/setup-test-venv).
"""
import argparse
import csv
import os
import subprocess
import threading
import time

import matplotlib.pyplot as plt

from benchlib import DEVEL_BIN, ROOT, best_of, percentile, stop_group, write_csv
from ur_rtde_client import MISSING, rtde_receive

EMULATOR = os.path.join(DEVEL_BIN, "emulator", "emulator")
URDF = os.path.join(ROOT, "models", "robots", "arm5_finger_gripper.urdf")
WAYS = ("no RTDE", "RTDE, no client", "ur_rtde at 500 Hz")


def address(k):
    return "127.0.3.%d" % (k + 1)  # ur_rtde dials 30004: each arm its own loopback address


def scene(n, rtde, path):
    with open(path, "w") as f:
        f.write("scene: {name: rtde_bench, frame_rate: 500, substeps: 1}\ndevices:\n")
        for k in range(n):
            extra = ", rtde_port: 30004, rtde_address: %s" % address(k) if rtde else ""
            f.write("  - {type: robot, name: arm_%d, pose: {xyz: [%d, 0, 0]}, params: {urdf: %s%s}}\n"
                    % (k, 2 * k, URDF, extra))


def read_loop(n, stop, counts):
    receivers = []
    t0 = time.monotonic()
    for k in range(n):
        while True:
            try:
                receivers.append(rtde_receive.RTDEReceiveInterface(address(k)))
                break
            except RuntimeError:
                if stop.is_set() or time.monotonic() - t0 > 20:
                    return
                time.sleep(0.1)
    start = [r.getTimestamp() for r in receivers]
    stop.wait()
    counts.extend(r.getTimestamp() - s for r, s in zip(receivers, start))  # sim s seen go by
    for r in receivers:
        r.disconnect()


def run_once(way, n, seconds, out, k):
    path = os.path.join(out, "rtde_%d.yaml" % n)
    scene(n, way != WAYS[0], path)
    name = "%s_%d_%d" % (way.split(" ")[0].replace(",", "").lower(), n, k)
    run_dir = os.path.join(out, "rtde_runs", name)
    os.makedirs(os.path.join(out, "rtde_logs"), exist_ok=True)
    log = open(os.path.join(out, "rtde_logs", name + ".stderr"), "w")
    p = subprocess.Popen([EMULATOR, path, "--no-ros", "--mode", "realtime", "--duration", str(seconds),
                          "--out", run_dir], stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    stop, counts = threading.Event(), []
    th = None
    if way == WAYS[2]:
        th = threading.Thread(target=read_loop, args=(n, stop, counts), daemon=True)
        th.start()
    try:
        t0 = time.monotonic()
        while True:  # wait4: the child's own CPU, its threads included
            pid, status, usage = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > t0 + seconds - 0.5:
                stop.set()  # the clients stop reading just before the emulator's run ends
            if time.monotonic() > t0 + seconds * 3 + 60:
                raise RuntimeError("the emulator did not finish: see %s" % log.name)
            time.sleep(0.05)
        p.returncode = os.waitstatus_to_exitcode(status)
    finally:
        stop.set()
        stop_group(p)
        if th:
            th.join(10)
    if p.returncode != 0:
        raise RuntimeError("the emulator failed (%s): see %s" % (p.returncode, log.name))
    with open(os.path.join(run_dir, "perf.csv")) as f:
        rows = list(csv.DictReader(f))[50:]  # past the start
    wall = [float(r["frame_wall_ms"]) for r in rows]
    cpu = [float(r["frame_cpu_ms"]) for r in rows]
    return wall, cpu, usage.ru_utime + usage.ru_stime, counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arms", default="1,10")
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default="bench_out")
    ap.add_argument("--smoke", action="store_true", help="one arm, 2 s, one run each")
    a = ap.parse_args()
    if rtde_receive is None:
        raise SystemExit(MISSING)
    if a.smoke:
        a.arms, a.seconds, a.runs = "1", 2.0, 1
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for n in [int(x) for x in a.arms.split(",")]:
        best = best_of(a.runs, WAYS, lambda way, k: run_once(way, n, a.seconds, a.out, k))
        for way in WAYS:
            mean, wall, cpu, process_cpu, counts = best[way]
            rows.append({"arms": n, "way": way, "frames": len(wall), "frame_ms_mean": round(mean, 4),
                         "frame_ms_p99": round(percentile(wall, 0.99), 4), "frame_ms_max": round(max(wall), 4),
                         "frame_cpu_ms_mean": round(sum(cpu) / len(cpu), 4),
                         "process_cpu_share": round(process_cpu / a.seconds, 4),
                         "client_saw_sim_s": round(sum(counts) / len(counts), 2) if counts else 0})
            print(rows[-1], flush=True)
        base = [r for r in rows if r["arms"] == n][0]
        for r in rows[-3:]:
            r["frame_vs_no_rtde"] = round(r["frame_ms_mean"] / base["frame_ms_mean"], 3)
            r["cpu_vs_no_rtde"] = round(r["process_cpu_share"] / max(base["process_cpu_share"], 1e-9), 3)
    write_csv(os.path.join(a.out, "rtde.csv"), rows)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    counts = sorted({r["arms"] for r in rows})
    for i, way in enumerate(WAYS):
        sel = [r for r in rows if r["way"] == way]
        xs = [counts.index(r["arms"]) + (i - 1) * 0.27 for r in sel]
        ax[0].bar(xs, [r["frame_ms_mean"] for r in sel], 0.27, label=way)
        ax[1].bar(xs, [r["process_cpu_share"] for r in sel], 0.27, label=way)
    for axis, label in zip(ax, ("frame wall time, mean (ms)", "emulator CPU (share of a core)")):
        axis.set_xticks(range(len(counts)))
        axis.set_xticklabels(["%d arm%s" % (c, "s" if c > 1 else "") for c in counts])
        axis.set_ylabel(label)
    ax[0].legend()
    fig.suptitle("RTDE at 500 Hz frames, realtime (best of %d)" % a.runs)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "rtde.png"), dpi=110)
    print("wrote rtde.csv, rtde.png in %s" % a.out)


if __name__ == "__main__":
    main()
