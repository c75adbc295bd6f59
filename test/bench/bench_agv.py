#!/usr/bin/python3
"""The paper's section 6.3 experiment: internally controlled AGVs (each wandering by itself, no
ROS traffic per AGV) from 1 to 10,000 in one emulator, free mode, collisions on; frame time and
the amortized cycle time per AGV, as the paper's figure 7(b).

  test/bench/bench_agv.py [--out DIR] [--quick | --smoke] [--ros]

Writes agv.csv and agv.png; each point is the best of three runs (--smoke: one short run of
small fleets, which ./scripts/test runs so that the benchmark cannot rot). Every run's stderr
is kept in DIR/agv_logs/. The CSV also says what share of the fleet moved in the timed window
(an AGV that bumps backs away by itself, so nearly all keep moving while they are timed).
Measures; asserts nothing.
"""
import argparse
import csv
import math
import os
import statistics
import subprocess
import sys
import tempfile

import yaml

from benchlib import percentile, plot_amortized, write_csv

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMULATOR = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "emulator")


def scene(n, ros=False):
    side = max(10.0, math.ceil(math.sqrt(n)) * 3.0)  # 3 m per AGV in each direction
    cols = int(math.ceil(math.sqrt(n)))
    devices = [{"type": "agv", "name": "agv_%d" % i,
                "pose": {"xyz": [(i % cols) * 3.0 - side / 2, (i // cols) * 3.0 - side / 2, 0],
                         "rpy": [0, 0, (0.7 * i) % (2 * math.pi)]},  # within the scene's range of angles
                "params": {"behaviour": "wander", "ros": ros}} for i in range(n)]
    return {"scene": {"name": "agv_fleet_%d" % n, "frame_rate": 100, "substeps": 1, "seed": 1},
            "entities": [{"name": "floor",
                          "shapes": [{"box": [side + 20, side + 20, 0.1], "pose": {"xyz": [0, 0, -0.05]}}]}],
            "devices": devices}


def run_fleet(n, ros, tmp, logs, duration):
    path = os.path.join(tmp, "fleet_%d_%d.yaml" % (n, ros))
    with open(path, "w") as f:
        yaml.safe_dump(scene(n, ros), f)
    out = os.path.join(tmp, "out_%d_%d" % (n, ros))
    args = [EMULATOR, path, "--mode", "free", "--duration", str(duration), "--out", out]
    env = dict(os.environ)
    listener = None
    if ros:
        import socket
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        env.update(ROS_MASTER_URI="http://127.0.0.1:%d" % s.getsockname()[1], ROS_IP="127.0.0.1")
        s.close()
        env.pop("ROS_HOSTNAME", None)
        args += ["--start-master", "--tf-rate", "0"]
    else:
        args += ["--no-ros"]
    log = open(os.path.join(logs, "agv_%d%s.stderr" % (n, "_ros" if ros else "")), "a")
    emu = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=log, text=True)
    if ros:
        listener = subprocess.Popen(["/usr/bin/python3", "-c", TF_LISTENER], env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, start_new_session=True)
    emu.wait(timeout=3600)
    log.close()
    if listener:
        listener.kill()
        listener.wait()
    if emu.returncode != 0:
        sys.exit("emulator failed at %d AGVs (exit %d): see %s" % (n, emu.returncode, log.name))
    perf = list(csv.DictReader(open(os.path.join(out, "perf.csv"))))
    timed = perf[len(perf) // 5:]  # the first fifth warms up
    frames = [float(x["frame_wall_ms"]) for x in timed]
    ms = statistics.median(frames)
    bumps = sum(1 for line in open(os.path.join(out, "events.jsonl")) if '"event":"bumper","value":true' in line)
    # the AGVs' bodies are the scene's only moving entities
    moving = statistics.mean(int(x["moved_entities"]) for x in timed) / n
    return {"agvs": n, "frame_ms_median": ms, "frame_ms_p99": percentile(frames, 0.99), "frame_ms_max": max(frames),
            "cpu_ms_median": statistics.median(float(x["frame_cpu_ms"]) for x in timed),
            "us_per_agv": 1000 * ms / n, "fps": 1000 / ms if ms > 0 else 0, "bumper_events": bumps,
            "moving_share": round(moving, 4)}


def best_of(runs, n, ros, tmp, logs, duration):
    """The least disturbed of `runs` runs (the lowest median frame time)."""
    rows = [run_fleet(n, ros, tmp, logs, duration) for _ in range(runs)]
    best = min(rows, key=lambda r: r["frame_ms_median"])
    print("%5d AGVs%s: frame %.3f ms (p99 %.3f, max %.3f; %.0f frames/s), %.3f us per AGV, %d bumper events, "
          "%.1f%% moving" % (n, " (ROS)" if ros else "", best["frame_ms_median"], best["frame_ms_p99"],
                             best["frame_ms_max"], best["fps"], best["us_per_agv"], best["bumper_events"],
                             100 * best["moving_share"]), flush=True)
    return dict(best, runs=runs)


TF_LISTENER = r"""
import rospy
from tf2_msgs.msg import TFMessage
rospy.init_node("bench_tf_listener", anonymous=True, disable_signals=True)
rospy.Subscriber("/tf", TFMessage, lambda m: None, queue_size=1)
rospy.spin()
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--smoke", action="store_true", help="one short run of 1, 10 and 100 AGVs (seconds)")
    ap.add_argument("--ros", action="store_true",
                    help="also with every AGV's localizer on ROS (pose and odom at 20 Hz) and a /tf listener, "
                         "up to 1,000 AGVs")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    counts = ([1, 10, 100] if a.smoke else [1, 10, 100, 1000, 10000] if a.quick
              else [1, 3, 10, 30, 100, 300, 1000, 3000, 10000])
    runs = 1 if a.smoke else 3
    logs = os.path.join(a.out, "agv_logs")
    os.makedirs(logs, exist_ok=True)
    rows = []
    series = [("internal", counts, False)]
    if a.ros:
        series.append(("ros_localizers_and_tf", [c for c in counts if c <= 1000], True))
    with tempfile.TemporaryDirectory() as tmp:
        for label, ns, ros in series:
            for n in ns:
                duration = 1 if a.smoke else 5 if n >= 3000 else 10
                rows.append(dict(best_of(runs, n, ros, tmp, logs, duration), mode=label))
    write_csv(os.path.join(a.out, "agv.csv"), rows)
    series = []
    for mode in ("internal", "ros_localizers_and_tf"):
        rs = [r for r in rows if r["mode"] == mode]
        if rs:
            series.append((mode.replace("_", " "), [r["agvs"] for r in rs], [r["frame_ms_median"] for r in rs],
                           [r["us_per_agv"] for r in rs]))
    plot_amortized(os.path.join(a.out, "agv.png"), series, "AGVs", "frame time (ms); dotted: 100 frames/s",
                   "amortized cycle time per AGV (us)", "AGV fleet, free mode, collisions on", hline=(0, 10))


if __name__ == "__main__":
    main()
