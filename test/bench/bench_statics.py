#!/usr/bin/python3
"""Static geometry at scale: N static boxes (1,000 to 100,000) and a ball that falls among them.
For each N: the wall time from start to the end of the first frame (scene parse, world build,
first collision pass), the mean frame time afterwards, and the resident memory, written to
bench_out/statics.csv and statics.png. Targets (issue 14): 100,000 statics start in under 10 s,
and the frame cost does not grow with N (static geometry is never tested against itself).

  test/bench/bench_statics.py [--counts 1000,10000,100000] [--smoke]
"""
import argparse
import csv
import math
import os
import subprocess
import threading
import time

from benchlib import DEVEL_BIN, ROOT, write_csv

EMULATOR = os.path.join(DEVEL_BIN, "emulator", "emulator")


def scene(n, path):
    side = int(math.ceil(math.sqrt(n)))
    with open(path, "w") as f:
        f.write("scene: {name: statics_%d}\nentities:\n" % n)
        f.write("  - {name: floor, shapes: [{box: [400, 400, 0.1]}], pose: {xyz: [0, 0, -0.05]}}\n")
        f.write("  - {name: ball, body: dynamic, mass: 1, pose: {xyz: [0.25, 0.25, 2]}, shapes: [{sphere: 0.1}]}\n")
        for i in range(n):
            x, y = (i % side) * 0.5 - side * 0.25, (i // side) * 0.5 - side * 0.25
            f.write("  - {name: s%d, pose: {xyz: [%.2f, %.2f, 0.5]}, shapes: [{box: [0.2, 0.2, 1]}]}\n" % (i, x, y))


def peak_rss_mb(pid, stop, box):
    while not stop.is_set():
        try:
            with open("/proc/%d/status" % pid) as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        box[0] = max(box[0], int(line.split()[1]) / 1024.0)
        except OSError:
            return
        time.sleep(0.1)


def run(n, out):
    path = os.path.join(out, "statics_%d.yaml" % n)
    scene(n, path)
    run_dir = os.path.join(out, "statics_%d" % n)
    t0 = time.time()
    p = subprocess.Popen([EMULATOR, path, "--no-ros", "--mode", "free", "--duration", "2", "--out", run_dir],
                         stderr=open(os.path.join(out, "statics_%d.stderr" % n), "w"))
    stop, box = threading.Event(), [0.0]
    th = threading.Thread(target=peak_rss_mb, args=(p.pid, stop, box), daemon=True)
    th.start()
    first_frame = None
    perf = os.path.join(run_dir, "perf.csv")
    while p.poll() is None:
        if first_frame is None and os.path.exists(perf) and os.path.getsize(perf) > 80:
            first_frame = time.time() - t0
        time.sleep(0.02)
    stop.set()
    total = time.time() - t0
    with open(perf) as f:
        frames = [float(r["frame_wall_ms"]) for r in csv.DictReader(f)]
    os.remove(path)
    return {"statics": n, "exit": p.returncode, "start_to_first_frames_s": round(first_frame or total, 2),
            "first_frame_ms": round(frames[0], 3), "frame_ms_mean": round(sum(frames[1:]) / max(1, len(frames) - 1), 4),
            "peak_rss_mb": round(box[0], 1), "total_s": round(total, 2)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--counts", default="1000,10000,100000")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    ap.add_argument("--smoke", action="store_true", help="1,000 and 5,000 only")
    a = ap.parse_args()
    counts = [1000, 5000] if a.smoke else [int(c) for c in a.counts.split(",")]
    os.makedirs(a.out, exist_ok=True)
    rows = [run(n, a.out) for n in counts]
    write_csv(os.path.join(a.out, "statics.csv"), rows)
    for r in rows:
        print(r)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    xs = [r["statics"] for r in rows]
    ax[0].loglog(xs, [r["start_to_first_frames_s"] for r in rows], "o-")
    ax[0].set_ylabel("start to first frames (s)")
    ax[1].semilogx(xs, [r["frame_ms_mean"] for r in rows], "s-")
    ax[1].set_ylabel("frame time (ms)")
    for x in ax:
        x.set_xlabel("static entities")
        x.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "statics.png"), dpi=110)


if __name__ == "__main__":
    main()
