#!/usr/bin/python3
"""The paper's section 6.3 experiment: internally controlled AGVs (each wandering by itself, no
ROS traffic per AGV) from 1 to 10,000 in one emulator, free mode, collisions on; frame time and
the amortized cycle time per AGV, as the paper's figure 7(b).

  test/bench/bench_agv.py [--out DIR] [--quick]

Writes agv.csv and agv.png. Measures; asserts nothing.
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

from benchlib import plot_amortized, write_csv

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EMULATOR = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "emulator")


def scene(n, ros=False):
    side = max(10.0, math.ceil(math.sqrt(n)) * 3.0)  # 3 m per AGV in each direction
    cols = int(math.ceil(math.sqrt(n)))
    devices = [{"type": "agv", "name": "agv_%d" % i,
                "pose": {"xyz": [(i % cols) * 3.0 - side / 2, (i // cols) * 3.0 - side / 2, 0], "rpy": [0, 0, 0.7 * i]},
                "params": {"behaviour": "wander", "ros": ros}} for i in range(n)]
    return {"scene": {"name": "agv_fleet_%d" % n, "frame_rate": 100, "substeps": 1, "seed": 1},
            "entities": [{"name": "floor",
                          "shapes": [{"box": [side + 20, side + 20, 0.1], "pose": {"xyz": [0, 0, -0.05]}}]}],
            "devices": devices}


def run_fleet(n, ros, tmp):
    path = os.path.join(tmp, "fleet_%d_%d.yaml" % (n, ros))
    with open(path, "w") as f:
        yaml.safe_dump(scene(n, ros), f)
    out = os.path.join(tmp, "out_%d_%d" % (n, ros))
    args = [EMULATOR, path, "--mode", "free", "--duration", "5" if n >= 3000 else "10", "--out", out]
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
    emu = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if ros:
        listener = subprocess.Popen(["/usr/bin/python3", "-c", TF_LISTENER], env=env, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, start_new_session=True)
    _, err = emu.communicate(timeout=3600)
    if listener:
        listener.kill()
        listener.wait()
    if emu.returncode != 0:
        sys.exit("emulator failed at %d AGVs: %s" % (n, err))
    perf = list(csv.DictReader(open(os.path.join(out, "perf.csv"))))
    ms = statistics.median(float(x["frame_wall_ms"]) for x in perf[len(perf) // 5:])
    bumps = sum(1 for line in open(os.path.join(out, "events.jsonl")) if '"event":"bumper","value":true' in line)
    print("%5d AGVs%s: frame %.3f ms (%.0f frames/s), %.3f us per AGV, %d bumper events" %
          (n, " (ROS)" if ros else "", ms, 1000 / ms, 1000 * ms / n, bumps), flush=True)
    return {"agvs": n, "frame_ms_median": ms, "us_per_agv": 1000 * ms / n, "fps": 1000 / ms if ms > 0 else 0,
            "bumper_events": bumps}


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
    ap.add_argument("--ros", action="store_true",
                    help="also with every AGV's localizer on ROS (pose and odom at 20 Hz) and a /tf listener, "
                         "up to 1,000 AGVs")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    counts = [1, 10, 100, 1000, 10000] if a.quick else [1, 3, 10, 30, 100, 300, 1000, 3000, 10000]
    rows = []
    series = [("internal", counts, False)]
    if a.ros:
        series.append(("ros_localizers_and_tf", [c for c in counts if c <= 1000], True))
    with tempfile.TemporaryDirectory() as tmp:
        for label, ns, ros in series:
            for n in ns:
                rows.append(dict(run_fleet(n, ros, tmp), mode=label))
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
