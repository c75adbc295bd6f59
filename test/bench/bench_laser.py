#!/usr/bin/python3
"""What AGVs' laser scanners cost the frame: N AGVs (1, 10 and 30 by default) wandering in a
hall with walls and pillars, free mode at 100 Hz frames, three ways taking turns: without
scanners, each AGV carrying a 541-beam scanner at 10 Hz (a safety scanner's rate), and the same
with the scanners' phases staggered over the ten frames of their period (`phase:`). Per way
and count, the best of three runs by mean frame time: the frame's wall time (mean, p99, max),
the mean of the frames in which the scanners scan, and the cost of a beam (what the scanners
added to the frames, over the beams they cast). The target (issue 19): 10 AGVs each with a
541-beam scanner at 10 Hz add less than 1 ms a frame.

  test/bench/bench_laser.py [--agvs 1,10,30] [--seconds 20] [--runs 3] [--out bench_out] [--smoke]

Writes laser.csv and laser.png; every run's stderr in laser_logs/.
"""
import argparse
import csv
import math
import os
import subprocess

import matplotlib.pyplot as plt
import yaml

from benchlib import DEVEL_BIN, best_of, percentile, write_csv

EMULATOR = os.path.join(DEVEL_BIN, "emulator", "emulator")
WAYS = ("no scanners", "541 beams at 10 Hz", "the same, phases staggered")
HALL = 24.0  # m


def scene(n, scanners, staggered=False):
    cols = int(math.ceil(math.sqrt(n)))
    step = (HALL - 6) / max(cols, 1)
    entities = [{"name": "floor", "shapes": [{"box": [HALL + 2, HALL + 2, 0.1], "pose": {"xyz": [0, 0, -0.05]}}]}]
    for k, (x, y, sx, sy) in enumerate([(0, HALL / 2, HALL, 0.2), (0, -HALL / 2, HALL, 0.2),
                                        (HALL / 2, 0, 0.2, HALL), (-HALL / 2, 0, 0.2, HALL)]):
        entities.append({"name": "wall_%d" % k, "pose": {"xyz": [x, y, 0.5]}, "shapes": [{"box": [sx, sy, 1.0]}]})
    for i in range(5):
        for j in range(5):  # pillars, for the beams to meet between the walls
            entities.append({"name": "pillar_%d_%d" % (i, j), "pose": {"xyz": [-8 + 4 * i + 2, -8 + 4 * j + 2, 1]},
                             "shapes": [{"cylinder": {"radius": 0.2, "length": 2}}]})
    devices = []
    for i in range(n):
        devices.append({"type": "agv", "name": "agv_%d" % i,
                        "pose": {"xyz": [-HALL / 2 + 3 + (i % cols) * step, -HALL / 2 + 3 + (i // cols) * step, 0],
                                 "rpy": [0, 0, (0.7 * i) % (2 * math.pi)]},
                        "params": {"behaviour": "wander", "ros": False}})
        if scanners:
            devices.append({"type": "laser_scanner", "name": "scanner_%d" % i, "rate": 10,
                            "pose": {"xyz": [0.45, 0, 0.2]}, "params": {"mount": "agv_%d" % i, "beams": 541}})
            if staggered:  # each in its own frame of the ten in its period, as unsynchronized scanners are
                devices[-1]["phase"] = (i % 10) * 0.01
    return {"scene": {"name": "laser_bench_%d" % n, "frame_rate": 100, "substeps": 1, "seed": 1},
            "entities": entities, "devices": devices}


def run_once(way, n, seconds, out, k):
    name = "%s_%d_%d" % (("none", "scanners", "staggered")[WAYS.index(way)], n, k)
    path = os.path.join(out, "laser_%s.yaml" % name)
    with open(path, "w") as f:
        yaml.safe_dump(scene(n, way != WAYS[0], way == WAYS[2]), f)
    run_dir = os.path.join(out, "laser_runs", name)
    os.makedirs(os.path.join(out, "laser_logs"), exist_ok=True)
    with open(os.path.join(out, "laser_logs", name + ".stderr"), "w") as log:
        p = subprocess.run([EMULATOR, path, "--no-ros", "--mode", "free", "--duration", str(seconds), "--out", run_dir],
                           stdout=log, stderr=subprocess.STDOUT, timeout=seconds * 50 + 120)
    if p.returncode != 0:
        raise RuntimeError("the emulator failed (%s): see %s" % (p.returncode, log.name))
    with open(os.path.join(run_dir, "perf.csv")) as f:
        rows = list(csv.DictReader(f))[100:]  # past the first second
    return [float(r["frame_wall_ms"]) for r in rows], [int(r["frame"]) for r in rows]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agvs", default="1,10,30")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out", default="bench_out")
    ap.add_argument("--smoke", action="store_true", help="10 AGVs, 3 s, one run each")
    a = ap.parse_args()
    if a.smoke:
        a.agvs, a.seconds, a.runs = "10", 3.0, 1
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for n in [int(x) for x in a.agvs.split(",")]:
        best = best_of(a.runs, WAYS, lambda way, k: run_once(way, n, a.seconds, a.out, k))
        base = best[WAYS[0]][0]
        for way in WAYS:
            mean, wall, frames = best[way]
            # a 10 Hz device runs in every tenth 100 Hz frame: the phase whose frames are longest
            by_phase = [[w for w, f in zip(wall, frames) if f % 10 == ph] for ph in range(10)]
            scan = max(by_phase, key=lambda ws: sum(ws) / max(len(ws), 1)) if way != WAYS[0] else []
            beams = n * 541 * len(wall) / 10 if way != WAYS[0] else 0
            rows.append({"agvs": n, "way": way, "frames": len(wall), "frame_ms_mean": round(mean, 4),
                         "frame_ms_p99": round(percentile(wall, 0.99), 4), "frame_ms_max": round(max(wall), 4),
                         "scan_frame_ms_mean": round(sum(scan) / len(scan), 4) if scan else 0,
                         "added_ms_per_frame": round(mean - base, 4),
                         "ns_per_beam": round((mean - base) * len(wall) * 1e6 / beams, 1) if beams else 0})
            print(rows[-1], flush=True)
    write_csv(os.path.join(a.out, "laser.csv"), rows)
    fig, ax = plt.subplots(figsize=(7, 4))
    counts = sorted({r["agvs"] for r in rows})
    for i, way in enumerate(WAYS):
        sel = [r for r in rows if r["way"] == way]
        ax.bar([counts.index(r["agvs"]) + (i - 1) * 0.27 for r in sel], [r["frame_ms_max"] for r in sel], 0.27,
               label=way)
    ax.axhline(0, color="black", lw=0.5)
    ax.set_xticks(range(len(counts)))
    ax.set_xticklabels(["%d AGVs" % c for c in counts])
    ax.set_ylabel("frame wall time, max (ms)")
    ax.set_title("AGVs with laser scanners, free mode at 100 Hz frames (best of %d)" % a.runs)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "laser.png"), dpi=110)
    print("wrote laser.csv, laser.png in %s" % a.out)


if __name__ == "__main__":
    main()
