#!/usr/bin/python3
"""The power-and-free conveyor's cost per trolley per frame (issue: conveyor benchmark).

  test/bench/bench_conveyor.py [--out DIR] [--quick | --smoke]

A 2 x (n * 1.6) m loop carries n = 10 ... 10,000 trolleys past 100 stops, every other one
blocking, so that queues form and break; the emulator runs each scene headless in free mode
(no ROS) and its perf.csv gives the frame times. Two series: bare trolleys (frames on tf only)
and trolleys with a carrier (a box, which the broad phase then carries too). Writes
conveyor.csv and conveyor.png (amortized cycle time per trolley against trolley count, as the
paper plots its experiments). Measures; asserts nothing.
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile

import yaml

from benchlib import percentile, plot_amortized, write_csv

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMULATOR = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "emulator")


def scene(n, carriers):
    # a 2 m wide loop 1.6 m long per trolley, as long as it stays within the span a scene may
    # have (1e4 m); a longer one is as wide as it must be
    length = min(max(200.0, n * 1.6), 9000.0)
    width = max(2.0, n * 1.6 - length)
    chain = {
        "speed": 0.5, "dog_pitch": 2.0, "trolley_length": 0.5,
        "track": {"corner_radius": 0.5, "segments": [
            {"name": "loop", "closed": True,
             "points": [[0, 0, 3], [length, 0, 3], [length, width, 3], [0, width, 3]]}]},
        "fleet": {"count": n, "spacing": 1.5, "first": max(length / 2 + n * 1.5 / 2, n * 1.5) + 1},
    }
    if carriers:
        chain["carrier"] = [{"box": [0.4, 0.05, 0.6]}]
    devices = [{"type": "pnf_chain", "name": "pnf", "params": chain}]
    perimeter = 2 * (length + width)
    for i in range(100):
        devices.append({"type": "pnf_stop", "name": "stop_%d" % i,
                        "params": {"chain": "pnf", "at": round(perimeter * (i + 0.5) / 100, 3),
                                   "start_blocked": i % 2 == 0}})
    return {"scene": {"name": "pnf_bench_%d" % n, "frame_rate": 100, "substeps": 1}, "devices": devices}


def measure(n, carriers, seconds, tmp, logs):
    path = os.path.join(tmp, "pnf_%d_%d.yaml" % (n, carriers))
    with open(path, "w") as f:
        yaml.safe_dump(scene(n, carriers), f)
    out = os.path.join(tmp, "out_%d_%d" % (n, carriers))
    log = os.path.join(logs, "conveyor_%d%s.stderr" % (n, "_carriers" if carriers else ""))
    with open(log, "a") as err:  # every run's stderr is kept
        r = subprocess.run([EMULATOR, path, "--no-ros", "--mode", "free", "--duration", str(seconds), "--out", out],
                           stdout=subprocess.DEVNULL, stderr=err, timeout=3600)
    if r.returncode != 0:
        sys.exit("emulator failed on %d trolleys (exit %d): see %s" % (n, r.returncode, log))
    rows = list(csv.DictReader(open(os.path.join(out, "perf.csv"))))
    ms = [float(x["frame_wall_ms"]) for x in rows[len(rows) // 5:]]  # after warm-up
    return {"frame_ms_median": statistics.median(ms), "frame_ms_mean": statistics.mean(ms),
            "frame_ms_p99": percentile(ms, 0.99), "frame_ms_max": max(ms)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--smoke", action="store_true", help="10 and 100 trolleys, 1 s each (./scripts/test runs it)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    logs = os.path.join(a.out, "conveyor_logs")
    os.makedirs(logs, exist_ok=True)
    runs = 1 if a.smoke else 3  # each point the least disturbed of three
    counts = [10, 100] if a.smoke else [10, 100, 1000, 10000] if a.quick else [10, 30, 100, 300, 1000, 3000, 10000]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for carriers in (False, True):
            for n in counts:
                seconds = 1 if a.smoke else 5 if n >= 3000 else 10
                m = min((measure(n, carriers, seconds, tmp, logs) for _ in range(runs)),
                        key=lambda r: r["frame_ms_median"])
                med = m["frame_ms_median"]
                rows.append(dict({"trolleys": n, "carriers": int(carriers)}, **m, us_per_trolley=1000 * med / n,
                                 runs=runs))
                print("%5d trolleys, carriers %-5s: frame %.3f ms (p99 %.3f, max %.3f), %.3f us per trolley"
                      % (n, carriers, med, m["frame_ms_p99"], m["frame_ms_max"], 1000 * med / n), flush=True)
    write_csv(os.path.join(a.out, "conveyor.csv"), rows)
    series = []
    for carriers in (0, 1):
        rs = [r for r in rows if r["carriers"] == carriers]
        series.append(("with carriers" if carriers else "bare trolleys", [r["trolleys"] for r in rs],
                       [r["frame_ms_median"] for r in rs], [r["us_per_trolley"] for r in rs]))
    plot_amortized(os.path.join(a.out, "conveyor.png"), series, "trolleys", "frame time (ms), 100 stops",
                   "amortized cycle time per trolley (us)", "power-and-free conveyor, free mode, no ROS",
                   hline=(1, 1.0))


if __name__ == "__main__":
    main()
