#!/usr/bin/python3
"""The core's benchmark harness: measures, writes CSV and PNG plots, never asserts a speed.

  test/bench/run_benchmarks.py [--out DIR] [--quick]

Writes to DIR (default bench_out/):
  core_frame.csv / .png  frame cost against moving (kinematic) entities, with 0 and 10,000
                         static entities, and the amortized cost per moving entity
  tf.csv / .png          the same with the ROS bridge publishing /tf every frame, with and
                         without a subscriber (another process)
  jitter.csv / .png      realtime pacing at 100 Hz: how late each frame started
  summary.md             the numbers, as ratios and scaling as well as times
Needs a build (scripts/build). The tf benchmark starts its own ROS master on loopback.
"""
import argparse
import os
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from benchlib import free_port, stop_group, write_csv  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator")


def run(args, env=None):
    out = subprocess.run(args, capture_output=True, text=True, env=env, timeout=1800)
    if out.returncode != 0:
        sys.exit("%s failed: %s" % (" ".join(args), out.stderr))
    return out.stdout.strip().splitlines()[-1].split(",")


def best_of(n, fn):
    """The fastest of n runs: the least disturbed by the other tenants of a shared machine."""
    rows = [fn() for _ in range(n)]
    return min(rows, key=lambda r: float(r[-1]))


def bench_frames(out, quick):
    counts = [0, 100, 300, 1000, 3000, 10000] if not quick else [0, 100, 1000]
    rows = []
    for statics in (0, 10000):
        for k in counts:
            frames = 20000 if k == 0 else max(200, 200000 // max(k, 1))
            r = best_of(3, lambda: run([os.path.join(BIN, "bench_core"), "frame", str(statics), str(k), str(frames)]))
            rows.append({"static": statics, "kinematic": k, "frames": frames, "us_per_frame": float(r[3])})
            print("frame cost: %5d static %5d kinematic: %9.2f us" % (statics, k, float(r[3])), flush=True)
    write_csv(os.path.join(out, "core_frame.csv"), rows)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for statics, style in ((0, "o-"), (10000, "s--")):
        rs = [r for r in rows if r["static"] == statics and r["kinematic"] > 0]
        ax[0].loglog([r["kinematic"] for r in rs], [r["us_per_frame"] for r in rs], style, label="%d static" % statics)
        ax[1].semilogx([r["kinematic"] for r in rs], [r["us_per_frame"] / r["kinematic"] for r in rs], style,
                       label="%d static" % statics)
    ax[0].set_xlabel("moving (kinematic) entities")
    ax[0].set_ylabel("frame cost (us)")
    ax[0].set_title("frame cost, no ROS")
    ax[1].set_xlabel("moving (kinematic) entities")
    ax[1].set_ylabel("amortized cost per moving entity (us)")
    ax[1].set_title("amortized (flat = linear scaling)")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
        a.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "core_frame.png"), dpi=110)
    plt.close(fig)
    return rows


SUBSCRIBER = r'''
import rospy
from tf2_msgs.msg import TFMessage
rospy.init_node("bench_tf_listener", anonymous=True, disable_signals=True)
n = [0]
def cb(m):
    n[0] += len(m.transforms)
rospy.Subscriber("/tf", TFMessage, cb, queue_size=1, tcp_nodelay=True)
rospy.spin()
'''


def bench_tf(out, quick):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_IP="127.0.0.1")
    env.pop("ROS_HOSTNAME", None)
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    rows = []
    try:
        time.sleep(2)
        for k in ([100, 1000, 3000] if not quick else [100, 1000]):
            frames = max(200, 100000 // k)
            for sub in (False, True):
                listener = None
                if sub:
                    listener = subprocess.Popen(["/usr/bin/python3", "-c", SUBSCRIBER], env=env, start_new_session=True,
                                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                    time.sleep(1.5)
                try:
                    r = run([os.path.join(BIN, "bench_tf"), str(k), str(frames)], env=env)
                finally:
                    if listener:
                        stop_group(listener)
                rows.append({"kinematic": k, "tf_subscriber": int(sub), "frames": frames, "us_per_frame": float(r[3])})
                print("tf every frame: %5d movers, subscriber %s: %9.2f us" % (k, sub, float(r[3])), flush=True)
    finally:
        stop_group(master)
    write_csv(os.path.join(out, "tf.csv"), rows)
    fig, ax = plt.subplots(figsize=(6, 4))
    for sub, style in ((0, "o-"), (1, "s--")):
        rs = [r for r in rows if r["tf_subscriber"] == sub]
        ax.loglog([r["kinematic"] for r in rs], [r["us_per_frame"] for r in rs], style,
                  label="/tf every frame, %s" % ("a subscriber" if sub else "no subscriber"))
    ax.set_xlabel("moving entities")
    ax.set_ylabel("frame cost (us)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tf.png"), dpi=110)
    plt.close(fig)
    return rows


def bench_jitter(out, quick):
    seconds = 10 if not quick else 3
    r = run([os.path.join(BIN, "bench_core"), "jitter", "100", str(seconds)])
    row = {"rate_hz": float(r[0]), "frames": int(r[1]), "p50_us": float(r[2]), "p99_us": float(r[3]),
           "max_us": float(r[4]), "overruns": int(r[5])}
    print("realtime pacing at 100 Hz: p50 %.1f us, p99 %.1f us, max %.1f us, %d overruns" %
          (row["p50_us"], row["p99_us"], row["max_us"], row["overruns"]), flush=True)
    write_csv(os.path.join(out, "jitter.csv"), [row])
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    ap.add_argument("--quick", action="store_true", help="fewer points, for a smoke run")
    ap.add_argument("--skip-tf", action="store_true", help="no ROS master needed")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    frames = bench_frames(a.out, a.quick)
    tf = [] if a.skip_tf else bench_tf(a.out, a.quick)
    jitter = bench_jitter(a.out, a.quick)

    def cost(s, k):
        return next(r["us_per_frame"] for r in frames if r["static"] == s and r["kinematic"] == k)
    ks = sorted({r["kinematic"] for r in frames if r["kinematic"] > 0})
    lines = ["# Core benchmark (%s)" % time.strftime("%Y-%m-%d"), "",
             "machine: %s, %d cores" % (os.uname().machine, os.cpu_count()), "",
             "| measure | value |", "|---|---|",
             "| empty frame (no entities, no devices) | %.2f us |" % cost(0, 0),
             "| 10,000 static, no moving | %.2f us (x%.2f the empty frame) |"
             % (cost(10000, 0), cost(10000, 0) / cost(0, 0)),
             "| 10,000 static + %d kinematic | %.1f us |" % (ks[-1] if ks[-1] <= 1000 else 1000,
                                                             cost(10000, min(1000, ks[-1])))]
    for k in ks:
        lines.append("| %d kinematic: per moving entity | %.3f us |" % (k, cost(0, k) / k))
    lines.append("| scaling: cost(%d) / cost(%d) for x%d entities | %.1f |" % (ks[-1], ks[0], ks[-1] // ks[0],
                                                                               cost(0, ks[-1]) / cost(0, ks[0])))
    for r in tf:
        lines.append("| /tf every frame, %d movers, subscriber %s | %.1f us |"
                     % (r["kinematic"], bool(r["tf_subscriber"]), r["us_per_frame"]))
    lines.append("| realtime 100 Hz start error p50 / p99 / max | %.0f / %.0f / %.0f us, %d overruns |" %
                 (jitter["p50_us"], jitter["p99_us"], jitter["max_us"], jitter["overruns"]))
    open(os.path.join(a.out, "summary.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
