#!/usr/bin/python3
"""The paper's physics experiments with the vibrating feeder (section 6.4, figures 8(b), 8(d)),
on models/feeder/feeder.yaml, free mode, no ROS:

- free flow: O-rings produced at a rate at the feed end hop to the far end and drop into the
  consumer box. The rate is raised run by run; each run lasts long enough for the count on the
  feeder to reach its steady state, whose frame time is measured. It stops when the frame rate
  falls under --min-fps (the paper went on until a few Hz) or the wall budget is spent.
- barrier: a constant rate with both barriers in (lowered to --barrier-height so that pockets
  fill in minutes, not hours) until the last pocket overflows: the first ring in the box.

For both: the frame time and the amortized cycle time per object against the object count;
the physics checked: the rings' mean forward speed along the feeder (from their transit
times) and the fraction ever found in or under the plate (ring_watch, every 25th frame).

  test/bench/bench_feeder.py [--rates 2,5,10,20,40,60,80] [--min-fps 5] [--budget 900] [--out DIR]

Writes feeder_flow.csv, feeder_barrier.csv and feeder_experiments.png, and every run's stderr in
DIR/feeder_logs/. Measures; asserts nothing.
"""
import argparse
import csv
import json
import os
import re
import subprocess
import sys
import tempfile
import time

from benchlib import ROOT, percentile, plot_amortized, write_csv

EMULATOR = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "emulator")
SCENE = os.path.join(ROOT, "models", "feeder", "feeder.yaml")
DEVICES = os.path.join(ROOT, "test", "bench", "feeder", "devices")
PATH_LENGTH = 1.2 - 0.08  # from the producer's outlet to the plate's far edge (m)


def scene_text(rate, barriers, barrier_height, watch_out):
    s = open(SCENE).read().replace("../workpieces/types.yaml", os.path.join(ROOT, "models", "workpieces", "types.yaml"))
    s = re.sub(r"params: \{type: o_ring, rate: [0-9.]+", "params: {type: o_ring, rate: %g" % rate, s)
    if barriers:
        s = s.replace("params: {size: [0.004, 0.29, 0.05]}",
                      "params: {size: [0.004, 0.29, %g], inserted: true}" % barrier_height)
    s += "  - {type: ring_watch, name: watch, pose: {xyz: [0, 0, 0.8]}, params: {out: %s}}\n" % watch_out
    return s


def run(rate, seconds, barriers, barrier_height, work, logs, stop_on_consume=False):
    tag = "%s_%g" % ("barrier" if barriers else "flow", rate)
    path = os.path.join(work, tag + ".yaml")
    watch = os.path.join(work, tag + "_watch.json")
    with open(path, "w") as f:
        f.write(scene_text(rate, barriers, barrier_height, watch))
    out = os.path.join(work, tag)
    cmd = [EMULATOR, path, "--no-ros", "--mode", "free", "--duration", str(seconds), "--python-path", DEVICES,
           "--out", out]
    t0 = time.time()
    log_path = os.path.join(logs, tag + ".stderr")
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log)
        events = os.path.join(out, "events.jsonl")
        while p.poll() is None:
            time.sleep(0.5)
            # the barrier run stops at the first ring in the box: the last pocket overflowed
            if stop_on_consume and os.path.exists(events) and '"event":"consumed"' in open(events).read():
                p.terminate()
        p.wait()
    if p.returncode != 0 and not (stop_on_consume and p.returncode == -15):
        sys.exit("the emulator failed on the feeder at %g rings/s (exit %d): see %s" % (rate, p.returncode, log_path))
    wall = time.time() - t0
    perf = list(csv.DictReader(open(os.path.join(out, "perf.csv"))))
    produced, consumed = {}, {}
    for line in open(os.path.join(out, "events.jsonl")):
        e = json.loads(line)
        if e["event"] == "produced":
            produced[e["workpiece"]] = e["t"]
        elif e["event"] == "consumed":
            consumed[e["workpiece"]] = e["t"]
    watched = json.load(open(watch)) if os.path.exists(watch) else {"rings_seen": 0, "rings_under_plate": 0}
    return perf, produced, consumed, watched, wall


def alive_at(t, produced, consumed):
    return sum(1 for w, tp in produced.items() if tp <= t and consumed.get(w, 1e30) > t)


def speed(produced, consumed):
    transits = [consumed[w] - produced[w] for w in consumed if w in produced]
    return (PATH_LENGTH / (sum(transits) / len(transits))) if transits else float("nan"), len(transits)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rates", default="2,5,10,20,40,60,80")
    ap.add_argument("--seconds", type=float, default=25.0,
                    help="sim time per free-flow run (its steady state: the last 40 %%)")
    ap.add_argument("--min-fps", type=float, default=5.0)
    ap.add_argument("--budget", type=float, default=900.0, help="wall seconds for the free-flow runs")
    ap.add_argument("--barrier-rate", type=float, default=20.0)
    ap.add_argument("--barrier-height", type=float, default=0.012)
    ap.add_argument("--barrier-seconds", type=float, default=120.0)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    flow = []
    logs = os.path.join(a.out, "feeder_logs")  # every run's stderr
    os.makedirs(logs, exist_ok=True)
    started = time.time()
    with tempfile.TemporaryDirectory() as work:
        for rate in [float(x) for x in a.rates.split(",")]:
            perf, produced, consumed, watched, wall = run(rate, a.seconds, False, 0, work, logs)
            steady = [r for r in perf if float(r["sim_time"]) >= a.seconds * 0.6]
            frames = [float(r["frame_wall_ms"]) for r in steady]
            counts = [alive_at(float(r["sim_time"]), produced, consumed) for r in steady[::25]]
            v, n_transits = speed(produced, consumed)
            row = {"rate_per_s": rate, "rings_on_feeder": round(sum(counts) / len(counts), 1),
                   "frame_ms_mean": round(sum(frames) / len(frames), 3),
                   "frame_ms_p99": round(percentile(frames, 0.99), 3),
                   "fps": round(1000 / (sum(frames) / len(frames)), 1),
                   "us_per_ring_per_frame": round(1000 * (sum(frames) / len(frames))
                                                  / max(1.0, sum(counts) / len(counts)), 2),
                   "forward_speed": round(v, 4), "transits": n_transits,
                   "rings_seen": watched["rings_seen"],
                   "under_plate_fraction": round(watched["rings_under_plate"] / max(1, watched["rings_seen"]), 4),
                   "wall_s": round(wall, 1)}
            print(row, flush=True)
            flow.append(row)
            if row["fps"] < a.min_fps or time.time() - started > a.budget:
                break
        # barrier: one run, a constant rate, until the last pocket overflows
        perf, produced, consumed, watched, wall = run(a.barrier_rate, a.barrier_seconds, True, a.barrier_height,
                                                      work, logs, stop_on_consume=True)
    barrier = []
    for r in perf[::50]:
        t = float(r["sim_time"])
        n = alive_at(t, produced, consumed)
        ms = float(r["frame_wall_ms"])
        barrier.append({"sim_time": t, "rings": n, "frame_ms": round(ms, 3),
                        "us_per_ring_per_frame": round(1000 * ms / max(1, n), 2)})
    overflow = min(consumed.values()) if consumed else None
    print({"barrier_rate": a.barrier_rate, "overflow_at_s": overflow,
           "rings_at_overflow": alive_at(overflow, produced, consumed) if overflow else None,
           "under_plate_fraction": round(watched["rings_under_plate"] / max(1, watched["rings_seen"]), 4),
           "wall_s": round(wall, 1)})
    write_csv(os.path.join(a.out, "feeder_flow.csv"), flow)
    write_csv(os.path.join(a.out, "feeder_barrier.csv"), barrier)
    # amortized, as the paper's figures: frame time and time per ring against the ring count
    b = [r for r in barrier if r["rings"] >= 5]
    series = [("free flow (steady states)", [r["rings_on_feeder"] for r in flow], [r["frame_ms_mean"] for r in flow],
               [r["us_per_ring_per_frame"] for r in flow]),
              ("barriers in (one run)", [r["rings"] for r in b], [r["frame_ms"] for r in b],
               [r["us_per_ring_per_frame"] for r in b])]
    plot_amortized(os.path.join(a.out, "feeder_experiments.png"), series, "O-rings on the feeder", "frame time (ms)",
                   "amortized cycle time per O-ring (us per frame)",
                   "Vibrating feeder: 100 Hz frames of 5 x 2 ms ODE steps")
    print("wrote feeder_flow.csv, feeder_barrier.csv, feeder_experiments.png in", a.out)


if __name__ == "__main__":
    main()
