#!/usr/bin/python3
"""The paper's performance experiments (section 6) in one command, into one folder:

- 6.3, internally controlled AGVs: the fleet grows, count after count, until the frame rate in
  free mode falls below --min-fps; frame rate, amortized cycle time and amortized CPU per AGV
  against the count (the paper's figure 7(b)). agv.csv, fig7_agvs.png.
- 6.4, physics-enabled objects on the vibrating feeder: free flow at rising production rates and
  one run with the barriers in (figures 8(b) and 8(d)). feeder_flow.csv, feeder_barrier.csv,
  fig8_feeder.png.
- 6.2, remote robots: N arms in one emulator driven at 125 Hz from one motion-control process on
  another host (a network namespace behind a veth link, shaped to the paper's 100 Mb/s where tc
  is installed; this process's host when no namespace can be made); late cycles, latency, and
  the CPU of each side. robots.csv, fig9_robots.png.

and summary.md with the tables, the machine and the commit. docs/experiments.md sets them
beside the paper's results.

  test/bench/experiments.py [--quick | --smoke] [--out DIR] [--only agv,feeder,robots]

Full: about an hour; --quick: about a quarter of an hour; --smoke: a minute (./scripts/test runs
it). Measures; asserts nothing.
"""
import argparse
import csv
import math
import os
import platform
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import bench_agv  # noqa: E402
from benchlib import ROOT, free_port, percentile, plt, stop_group, write_csv  # noqa: E402

PYTHON = "/usr/bin/python3"

# per mode: AGV counts to try (stopping below --min-fps), runs per point, sim seconds per run;
# the feeder's and the robots' benchmark options
PLANS = {
    "smoke": {"agvs": [1, 10, 100], "agv_runs": 1, "agv_seconds": 1, "grow_frames": 50,
              "feeder": ["--rates", "5", "--seconds", "4", "--budget", "30", "--barrier-seconds", "3"],
              "robots": ["--counts", "1,2", "--seconds", "2", "--runs", "1"]},
    "quick": {"agvs": [1, 3, 10, 30, 100, 300, 1000, 3000, 10000], "agv_runs": 2, "agv_seconds": 5, "grow_frames": 200,
              "feeder": ["--rates", "2,10,40", "--seconds", "20", "--budget", "300", "--barrier-seconds", "90"],
              "robots": ["--counts", "1,5,10,25,50", "--seconds", "5", "--runs", "2"]},
    "full": {"agvs": [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000, 20000, 50000], "agv_runs": 3,
             "agv_seconds": 10, "grow_frames": 500,
             "feeder": [],
             "robots": ["--counts", "1,2,5,10,20,50,100", "--seconds", "10", "--runs", "3"]},
}


def agv_experiment(plan, min_fps, out, grown):
    """Section 6.3, a run per count: the fleet grows until the frame rate falls below min_fps.
    `grown`: the rows of the one-run experiment, drawn beside."""
    logs = os.path.join(out, "agv_logs")
    os.makedirs(logs, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in plan["agvs"]:
            seconds = plan["agv_seconds"] if n < 3000 else max(1, plan["agv_seconds"] // 2)
            r = bench_agv.best_of(plan["agv_runs"], n, False, tmp, logs, seconds)
            r["cpu_us_per_agv"] = 1000 * r["cpu_ms_median"] / n
            rows.append(r)
            if r["fps"] < min_fps:
                break
    write_csv(os.path.join(out, "agv.csv"), rows)
    n = [r["agvs"] for r in rows]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    g = [r["agvs"] for r in grown]
    ax[0].loglog(n, [r["fps"] for r in rows], "o-", label="a run per count")
    ax[1].semilogx(g, [r["us_per_agv"] for r in grown], "^:", label="added while running (one run)")
    ax[2].semilogx(g, [r["cpu_us_per_agv"] for r in grown], "^:", label="added while running (one run)")
    if grown:
        ax[0].loglog(g, [r["fps"] for r in grown], "^:", label="added while running (one run)")
    ax[0].axhline(min_fps, color="grey", ls=":", lw=0.8, label="the threshold, %g frames/s" % min_fps)
    ax[0].set_ylabel("frame rate, free mode (frames/s)")
    ax[1].semilogx(n, [r["us_per_agv"] for r in rows], "o-", label="a run per count (median frame)")
    ax[1].set_ylabel("amortized cycle time per AGV (us)")
    ax[2].semilogx(n, [r["cpu_us_per_agv"] for r in rows], "s--", label="a run per count (process CPU)")
    ax[2].set_ylabel("amortized CPU per AGV and frame (us)")
    for a in ax:
        a.set_xlabel("AGVs")
        a.grid(True, which="both", alpha=0.3)
        a.legend()
    fig.suptitle("Section 6.3: internally controlled AGVs (wandering, collisions and bumpers on), 100 Hz frames")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig7_agvs.png"), dpi=110)
    plt.close(fig)
    return rows


def grow_scene(max_agvs):
    side = max(20.0, math.ceil(math.sqrt(max_agvs)) * 3.0 + 20)
    return {"scene": {"name": "agv_fleet_growing", "frame_rate": 100, "substeps": 1, "seed": 1},
            "entities": [{"name": "floor", "shapes": [{"box": [side, side, 0.1], "pose": {"xyz": [0, 0, -0.05]}}]}]}


def agv_entries(first, last, cols):
    """AGVs first..last-1 on the growing grid, wandering by themselves (no ROS traffic each)."""
    rows = []
    for i in range(first, last):
        x, y = (i % cols) * 3.0 - cols * 1.5, (i // cols) * 3.0 - cols * 1.5
        rows.append("- {type: agv, name: agv_%d, pose: {xyz: [%g, %g, 0], rpy: [0, 0, %.4f]}, "
                    "params: {behaviour: wander, ros: false}}" % (i, x, y, (0.7 * i) % (2 * math.pi)))
    return "\n".join(rows) + "\n"


class PerfTail:
    """The rows of a growing perf.csv, read as they come: a free-mode run with few AGVs writes a
    million lines a second, and reading the whole file at every poll would take a core from the
    run being timed."""

    def __init__(self, path):
        self.path, self.offset, self.header = path, 0, None

    def read(self):
        """The rows written since the last call."""
        try:
            with open(self.path, "rb") as f:
                f.seek(self.offset)
                chunk = f.read()
        except OSError:
            return []
        end = chunk.rfind(b"\n") + 1  # whole lines only; the rest is read next time
        self.offset += end
        rows = []
        for line in chunk[:end].decode().splitlines():
            if self.header is None:
                self.header = line.split(",")
            else:
                rows.append(dict(zip(self.header, line.split(","))))
        return rows


def die_with_parent():
    """In the child, before exec: the emulator ends when this process does, however it ends."""
    import ctypes
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def agv_growth_experiment(plan, min_fps, out):
    """Section 6.3 as the paper ran it: one emulator run, AGVs added while it runs (through
    /emulator/add_devices), the frame rate logged against the count until it falls below min_fps."""
    import rospy
    from emulator_msgs.srv import AddDevices
    counts = plan["agvs"]
    cols = int(math.ceil(math.sqrt(counts[-1])))
    work = os.path.join(out, "agv_growth_run")
    os.makedirs(work, exist_ok=True)
    scene_path = os.path.join(work, "scene.yaml")
    with open(scene_path, "w") as f:
        yaml.safe_dump(grow_scene(counts[-1]), f)
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_IP="127.0.0.1")
    env.pop("ROS_HOSTNAME", None)
    os.environ.update(ROS_MASTER_URI=env["ROS_MASTER_URI"], ROS_IP="127.0.0.1")
    log = open(os.path.join(out, "agv_growth.stderr"), "w")
    # /tf and /clock all but off: the fleet is timed, not its publication
    emu = subprocess.Popen([bench_agv.EMULATOR, scene_path, "--mode", "free", "--start-master", "--tf-rate", "0.01",
                            "--clock-rate", "1", "--out", work], env=env, stdout=subprocess.DEVNULL, stderr=log,
                           start_new_session=True, preexec_fn=die_with_parent)
    perf = PerfTail(os.path.join(work, "perf.csv"))
    rows = []
    try:
        rospy.init_node("experiments", anonymous=True, disable_signals=True)  # waits for the emulator's master
        rospy.wait_for_service("/emulator/add_devices", timeout=60)
        add = rospy.ServiceProxy("/emulator/add_devices", AddDevices)
        have = 0
        for n in counts:
            r = add(yaml=agv_entries(have, n, cols))
            if not r.success:
                sys.exit("adding AGVs %d..%d was refused: %s" % (have, n - 1, r.message))
            have = n
            # frames with the whole fleet (the first ten let it settle)
            deadline = time.time() + 120
            timed = []
            while time.time() < deadline:
                timed += [x for x in perf.read() if int(x["devices"]) == n]
                if len(timed) >= plan["grow_frames"] + 10:
                    break
                time.sleep(0.2)
            timed = timed[10:]
            if not timed:
                sys.exit("no frames with %d AGVs within 2 minutes: see %s" % (n, log.name))
            frames = [float(x["frame_wall_ms"]) for x in timed]
            ms = statistics.median(frames)
            cpu = statistics.median(float(x["frame_cpu_ms"]) for x in timed)
            row = {"agvs": n, "fps": 1000 / ms if ms > 0 else 0, "frame_ms_median": ms,
                   "frame_ms_p99": percentile(frames, 0.99), "frame_ms_max": max(frames), "us_per_agv": 1000 * ms / n,
                   "cpu_us_per_agv": 1000 * cpu / n,
                   "moving_share": round(statistics.mean(int(x["moved_entities"]) for x in timed) / n, 4),
                   "frames": len(timed)}
            print("  %5d AGVs added while running: %.0f frames/s, %.3f us per AGV" % (n, row["fps"], row["us_per_agv"]),
                  flush=True)
            rows.append(row)
            if row["fps"] < min_fps:
                break
    finally:
        stop_group(emu)
        log.close()
    write_csv(os.path.join(out, "agv_growth.csv"), rows)
    return rows


def run_bench(script, args, out, log_name):
    """A benchmark of test/bench, its output into `out`; its own output kept in log_name."""
    with open(os.path.join(out, log_name), "w") as log:
        p = subprocess.run([PYTHON, os.path.join(HERE, script), "--out", out, *args], stdout=log,
                           stderr=subprocess.STDOUT)
    if p.returncode != 0:
        sys.exit("%s failed (exit %d): see %s" % (script, p.returncode, os.path.join(out, log_name)))


def rows_of(path):
    return list(csv.DictReader(open(path))) if os.path.exists(path) else []


def cell(v):
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return str(int(f)) if f.is_integer() and abs(f) < 1e15 else "%.4g" % f


def table(rows, cols):
    if not rows:
        return "(not run)\n"
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(r.get(c, "")) for c in cols) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def machine():
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")),
               platform.processor())
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    return "%s, %d cores, Linux %s, Python %s; commit %s; %s" % (
        cpu, os.cpu_count(), platform.release(), platform.python_version(), commit or "?", when)


def summary(out, mode, min_fps, took):
    agv = rows_of(os.path.join(out, "agv.csv"))
    flow = rows_of(os.path.join(out, "feeder_flow.csv"))
    barrier = rows_of(os.path.join(out, "feeder_barrier.csv"))
    robots = rows_of(os.path.join(out, "robots.csv"))
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write("# The paper's experiments, %s run\n\n%s. Took %.0f s.\n\n" % (mode, machine(), took))
        f.write("## 6.3 Internally controlled AGVs (fig7_agvs.png)\n\nUntil the frame rate fell below %g frames/s; "
                "each point the least disturbed of its runs.\n\n" % min_fps)
        cols = ["agvs", "fps", "frame_ms_median", "frame_ms_p99", "frame_ms_max", "us_per_agv", "cpu_us_per_agv",
                "moving_share"]
        f.write("Added while the emulator runs (one run, /emulator/add_devices):\n\n")
        f.write(table(rows_of(os.path.join(out, "agv_growth.csv")), cols))
        f.write("\nA run per count:\n\n")
        f.write(table(agv, cols))
        f.write("\n## 6.4 Vibrating feeder (fig8_feeder.png)\n\nFree flow, steady states:\n\n")
        f.write(table(flow, ["rate_per_s", "rings_on_feeder", "fps", "frame_ms_mean", "frame_ms_p99",
                             "us_per_ring_per_frame", "forward_speed", "under_plate_fraction"]))
        if barrier:
            last = barrier[-1]
            f.write("\nBarriers in: %d samples; at the end %s rings, %s ms a frame, %s us per ring.\n"
                    % (len(barrier), last["rings"], last["frame_ms"], last["us_per_ring_per_frame"]))
        f.write("\n## 6.2 Remote robots (fig9_robots.png)\n\n%s\n\n" % (robots[0]["link"] if robots else ""))
        f.write(table(robots, ["robots", "late_cycles", "missed_cycles", "failed_moves", "commands_waited_frame",
                               "commands_measured", "latency_p50_ms",
                               "latency_p99_ms", "latency_max_ms", "frame_p99_ms", "frame_max_ms",
                               "controller_cpu_share", "emulator_cpu_share"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true")
    g.add_argument("--smoke", action="store_true")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "experiments"))
    ap.add_argument("--only", default="agv,feeder,robots")
    ap.add_argument("--min-fps", type=float, default=60.0, help="6.3 stops at the first count below this frame rate")
    a = ap.parse_args()
    mode = "smoke" if a.smoke else "quick" if a.quick else "full"
    plan = PLANS[mode]
    only = set(a.only.split(","))
    os.makedirs(a.out, exist_ok=True)
    t0 = time.time()
    if "agv" in only:
        print("6.3: AGVs added while the emulator runs", flush=True)
        grown = agv_growth_experiment(plan, a.min_fps, a.out)
        print("6.3: AGVs, a run per count", flush=True)
        agv_experiment(plan, a.min_fps, a.out, grown)
    if "feeder" in only:
        print("6.4: the vibrating feeder", flush=True)
        run_bench("bench_feeder.py", plan["feeder"], a.out, "feeder.log")
        shutil.move(os.path.join(a.out, "feeder_experiments.png"), os.path.join(a.out, "fig8_feeder.png"))
    if "robots" in only:
        print("6.2: remote robots", flush=True)
        run_bench("bench_robots.py", plan["robots"] + ["--remote", "auto", "--link-rate", "100mbit"], a.out,
                  "robots.log")
        shutil.move(os.path.join(a.out, "robots.png"), os.path.join(a.out, "fig9_robots.png"))
    summary(a.out, mode, a.min_fps, time.time() - t0)
    print("wrote", a.out, flush=True)


if __name__ == "__main__":
    main()
