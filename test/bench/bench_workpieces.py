#!/usr/bin/python3
"""Workpiece benchmarks (the workpieces issue): frame cost against frozen workpieces, the body
pool against keeping every workpiece dynamic, and vision `locate` latency.

  test/bench/bench_workpieces.py [--out DIR] [--quick] [--skip-vision]

Writes workpieces.csv, workpieces.png, vision.csv and prints a summary. Measures; asserts
nothing. The vision part starts its own ROS master on a free loopback port.
"""
import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402

from benchlib import stop_group, write_csv  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator")


def run(*args):
    r = subprocess.run([os.path.join(BIN, "bench_workpieces"), *map(str, args)], capture_output=True, text=True,
                       timeout=3600)
    if r.returncode != 0:
        sys.exit("bench_workpieces %s failed: %s" % (args, r.stderr))
    n, us, dyn, frozen = r.stdout.strip().split(",")
    return float(us), int(dyn), int(frozen)


def best_of(k, *args):
    return min((run(*args) for _ in range(k)), key=lambda x: x[0])


def vision_latency(quick):
    port = socket.socket()
    port.bind(("127.0.0.1", 0))
    p = port.getsockname()[1]
    port.close()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % p, ROS_IP="127.0.0.1")
    env.pop("ROS_HOSTNAME", None)
    scene = {
        "scene": {"name": "vision_bench", "frame_rate": 100, "substeps": 5},
        "include": [os.path.join(ROOT, "models", "workpieces", "types.yaml")],
        "entities": [{"name": "floor", "shapes": [{"box": [4, 4, 0.1], "pose": {"xyz": [0, 0, -0.05]}}]}],
        "devices": [
            {"type": "vision_system", "name": "cam", "pose": {"xyz": [0, 0, 1.2], "rpy": [3.14159265, 0, 0]},
             "params": {"fov_h_deg": 70, "fov_v_deg": 70, "far": 2.0}},
        ],
    }
    for i in range(100):  # 100 producers on a grid, one plate each: 100 in view
        scene["devices"].append({"type": "workpiece_producer", "name": "p%d" % i,
                                 "pose": {"xyz": [(i % 10) * 0.12 - 0.54, (i // 10) * 0.12 - 0.54, 0.02]}})
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "vision_bench.yaml")
        with open(path, "w") as f:
            yaml.safe_dump(scene, f)
        emu = subprocess.Popen([os.path.join(BIN, "emulator"), path, "--start-master", "--mode", "realtime"], env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            client = subprocess.run(["/usr/bin/python3", "-c", VISION_CLIENT, str(20 if quick else 100)], env=env,
                                    capture_output=True, text=True, timeout=300)
            if client.returncode != 0:
                sys.exit("vision client failed: " + client.stderr)
            lines = [line for line in client.stdout.splitlines() if line.startswith("LATENCIES ")]
            if not lines:
                sys.exit("vision client printed no latencies: " + client.stdout[-500:] + client.stderr[-500:])
            lat = [float(x) for x in lines[-1].split()[1:]]
            comp = [line for line in client.stdout.splitlines() if line.startswith("COMPUTE ")][-1].split()[1:]
        finally:
            stop_group(emu, timeout=30)
    lat.sort()
    return lat, float(comp[0]), float(comp[1])


VISION_CLIENT = r'''
import sys, time
import rospy
from emulator_msgs.srv import Locate, Produce
rospy.init_node("vision_bench", anonymous=True, disable_signals=True)
for i in range(100):
    rospy.wait_for_service("/p%d/produce" % i, 60)
    assert rospy.ServiceProxy("/p%d/produce" % i, Produce)(workpiece_type="plate", order_id="b").accepted
rospy.wait_for_service("/cam/locate", 60)
locate = rospy.ServiceProxy("/cam/locate", Locate, persistent=True)
t0 = time.time()
while len(locate(workpiece_type="", frame="").workpieces) < 100 and time.time() - t0 < 60:
    time.sleep(0.2)
n = len(locate(workpiece_type="", frame="").workpieces)
assert n >= 95, "only %d in view" % n
out = []
for _ in range(int(sys.argv[1])):
    t = time.perf_counter()
    locate(workpiece_type="", frame="")
    out.append((time.perf_counter() - t) * 1000)
from diagnostic_msgs.msg import DiagnosticArray
compute = None
t0 = time.time()
while compute is None and time.time() - t0 < 10:
    d = rospy.wait_for_message("/diagnostics", DiagnosticArray, 10)
    for st in d.status:
        if st.name == "emulator: cam":
            compute = {kv.key: kv.value for kv in st.values}
print("COMPUTE %s %s" % (compute["locate_ms_mean"], compute["locate_ms_max"]))
print("LATENCIES " + " ".join("%.3f" % x for x in out))
'''


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--skip-vision", action="store_true")
    ap.add_argument("--smoke", action="store_true", help="the smallest point of each, once (./scripts/test runs it)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    runs = 1 if a.smoke else 3
    for n in ([10] if a.smoke else [10, 100, 1000, 10000] if not a.quick else [10, 1000, 10000]):
        us, dyn, frozen = best_of(runs, "frozen", n, 300)
        rows.append({"experiment": "frozen_plus_20_moving", "workpieces": n, "mode": "pool", "us_per_frame": us})
        print("%5d frozen + 20 moving: %8.1f us per frame" % (n, us), flush=True)
    for n in ([100] if a.smoke else [100, 300, 1000] if not a.quick else [100, 1000]):
        for mode, freeze, sleep in (("pool", 1, 1), ("all_dynamic_sleeping", 0, 1), ("all_dynamic_awake", 0, 0)):
            us, dyn, frozen = best_of(runs, "resting", n, freeze, sleep, 100)
            rows.append({"experiment": "resting", "workpieces": n, "mode": mode, "us_per_frame": us})
            print("%5d resting, %-22s %10.1f us per frame (%d dynamic, %d frozen)"
                  % (n, mode + ":", us, dyn, frozen), flush=True)
    write_csv(os.path.join(a.out, "workpieces.csv"), rows)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    fr = [r for r in rows if r["experiment"] == "frozen_plus_20_moving"]
    ax[0].semilogx([r["workpieces"] for r in fr], [r["us_per_frame"] for r in fr], "o-")
    ax[0].set_xlabel("frozen workpieces (plus 20 moving)")
    ax[0].set_ylabel("frame cost (us)")
    ax[0].set_ylim(bottom=0)
    for mode, style in (("pool", "o-"), ("all_dynamic_sleeping", "s--"), ("all_dynamic_awake", "^:")):
        rs = [r for r in rows if r["experiment"] == "resting" and r["mode"] == mode]
        ax[1].loglog([r["workpieces"] for r in rs], [r["us_per_frame"] for r in rs], style,
                     label=mode.replace("_", " "))
    ax[1].set_xlabel("workpieces at rest")
    ax[1].set_ylabel("frame cost (us)")
    ax[1].legend()
    for x in ax:
        x.grid(True, which="both", alpha=0.3)
    fig.suptitle("workpieces: frozen skins and the body pool (no ROS)")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "workpieces.png"), dpi=110)
    biggest = max(r["workpieces"] for r in rows if r["experiment"] == "resting")
    resting = {r["mode"]: r["us_per_frame"] for r in rows
               if r["experiment"] == "resting" and r["workpieces"] == biggest}
    print("%d at rest: all-dynamic (sleeping) / pool = %.0fx, all-dynamic (awake) / pool = %.0fx" %
          (biggest, resting["all_dynamic_sleeping"] / resting["pool"], resting["all_dynamic_awake"] / resting["pool"]))
    if not a.skip_vision:
        lat, c_mean, c_max = vision_latency(a.quick)
        p50, p99 = statistics.median(lat), lat[min(len(lat) - 1, int(0.99 * (len(lat) - 1)))]
        with open(os.path.join(a.out, "vision.csv"), "w") as f:
            f.write("calls,p50_ms,p99_ms,max_ms,compute_mean_ms,compute_max_ms\n%d,%.3f,%.3f,%.3f,%.3f,%.3f\n"
                    % (len(lat), p50, p99, lat[-1], c_mean, c_max))
        print("vision locate, 100 workpieces in view: computing it %.2f ms mean (%.2f max); the service's round trip "
              "p50 %.2f ms, p99 %.2f ms (it waits for the next frame at 100 Hz: up to 10 ms)"
              % (c_mean, c_max, p50, p99))


if __name__ == "__main__":
    main()
