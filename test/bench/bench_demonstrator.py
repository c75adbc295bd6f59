#!/usr/bin/python3
"""The demonstrator's performance: the whole plant (models/demonstrator, 100 Hz frames) with all
its production controllers, running the short order list, in each mode (the least disturbed of
`--runs` runs, the modes taking turns):

- realtime (x1): the emulator's frame time p50 / p99 / max and overruns (target: none), from its
  perf.csv, also after the first second of sim time (the launch's nodes starting);
- free (lockstep with the motion controller and the driving AGVs): the real-time factor, sim
  seconds per wall second from the first frame to the end (target: 20x or more), and how long
  the frames waited for the motion controller (its hold a frame) and for the path followers;
- free_topic: the same with the lockstep acks on /lockstep only (the emulator's UDP endpoint
  off), for the comparison;
- both: the CPU each process used, as a share of one core over the run, and the emulator's share
  of all the CPU the run used (is the emulator, or are the controllers, the cost?).

  test/bench/bench_demonstrator.py [--modes realtime,free,free_topic] [--orders FILE] [--max-sim-time S] [--runs 3]
                                   [--out DIR]

Writes demonstrator.csv (one row per mode), demonstrator_cpu.csv (one row per mode and process)
and demonstrator.png; every run's logs in DIR/demonstrator_runs/. Measures; asserts nothing. Each
run has a master of its own on a free loopback port and its own ROS_HOME.
"""
import argparse
import json
import os
import shutil
import subprocess
import time

import matplotlib.pyplot as plt
import numpy as np

from benchlib import ROOT, free_port, percentile, stop_group, write_csv

TICK = os.sysconf("SC_CLK_TCK")
WARMUP_S = 1.0  # s of sim time at the start, reported apart (the nodes starting)


def descendants(root_pid):
    """pid -> (name, cpu seconds) of root_pid and every process below it."""
    procs = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % d) as f:
                stat = f.read()
            with open("/proc/%s/cmdline" % d, "rb") as f:
                cmd = f.read().split(b"\0")
        except OSError:
            continue
        rest = stat[stat.rindex(")") + 2:].split()
        procs[int(d)] = (int(rest[1]), (int(rest[11]) + int(rest[12])) / TICK, cmd)
    out, todo = {}, [root_pid]
    while todo:
        p = todo.pop()
        if p in procs:
            out[p] = procs[p]
            todo += [c for c, v in procs.items() if v[0] == p]
    return out


def node_name(cmd):
    for a in cmd:
        if a.startswith(b"__name:="):
            return a[8:].decode()
    args = [os.path.basename(a.decode()) for a in cmd if a]
    if args and args[0].startswith("python") and len(args) > 1:
        args = args[1:]  # a script: its name (roslaunch, rosmaster)
    return args[0] if args else None


def last_sim_time(perf):
    try:
        with open(perf, "rb") as f:
            f.seek(0, 2)
            f.seek(max(0, f.tell() - 400))
            lines = f.read().decode(errors="replace").strip().splitlines()
        return float(lines[-1].split(",")[1]) if len(lines) > 1 and lines[-1][0].isdigit() else None
    except (OSError, ValueError, IndexError):
        return None


def frame_table(perf):
    """perf.csv's sim_time, frame_wall_ms and overruns, one row a frame. By the header's names:
    perf.csv gained columns (the frame's CPU time), and a column read by its number had the last
    frame's CPU time reported as the run's overruns."""
    with open(perf) as f:
        header = f.readline().strip().split(",")
    return np.loadtxt(perf, delimiter=",", skiprows=1,
                      usecols=[header.index(c) for c in ("sim_time", "frame_wall_ms", "overruns")], ndmin=2)


def loop_factor(perf, after=WARMUP_S):
    """The real-time factor from perf.csv alone, after the first `after` s of sim time: sim time
    over the frames' wall time plus their waits for the lockstep clients (free mode), with no
    sampling of the file while it grows. None where perf.csv has no wait_ms column."""
    with open(perf) as f:
        header = f.readline().strip().split(",")
    if "wait_ms" not in header:
        return None
    t = np.loadtxt(perf, delimiter=",", skiprows=1, ndmin=2,
                   usecols=[header.index(c) for c in ("sim_time", "frame_wall_ms", "wait_ms")])
    t = t[t[:, 0] > after]
    wall = (t[:, 1].sum() + t[:, 2].sum()) / 1e3
    return round(float(t[-1, 0] - t[0, 0]) / wall, 2) if len(t) > 1 and wall > 0 else None


def run(mode, orders, max_sim_time, workdir, k=0):
    out = os.path.join(workdir, "%s_%d" % (mode, k + 1))
    os.makedirs(out, exist_ok=True)
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_IP="127.0.0.1",
               ROS_HOME=os.path.join(out, "ros_home"))
    # free_topic: free mode with the lockstep acks on /lockstep only (no UDP endpoint)
    launch_mode, lockstep_port = ("free", -1) if mode == "free_topic" else (mode, 0)
    cmd = ["roslaunch", "-p", str(port), "production_control", "demonstrator.launch", "mode:=" + launch_mode,
           "lockstep_port:=%d" % lockstep_port, "rate_factor:=1", "orders:=" + orders,
           "max_sim_time:=%g" % max_sim_time, "out:=" + out]
    launch = subprocess.Popen(cmd, env=env, stdout=open(os.path.join(out, "roslaunch.log"), "w"),
                              stderr=subprocess.STDOUT, start_new_session=True)
    perf = os.path.join(out, "perf.csv")
    cpu = {}   # pid -> (name, cpu s): the last reading of every process, also of those gone since
    cpu_at_first = {}   # pid -> cpu s at the first frame's reading: what start-up cost, outside the timed window
    cpu_at_end = {}     # pid -> cpu s at the last reading that saw the frames advance
    first = None
    sim_at_end = None
    try:
        while launch.poll() is None:
            for pid, (ppid, secs, argv) in descendants(launch.pid).items():
                # the name from the first reading: a process that has exited has no command line
                cpu[pid] = (cpu[pid][0] if pid in cpu else node_name(argv) or "?", secs)
            t = last_sim_time(perf)
            if t is not None:
                if first is None:
                    first = (time.monotonic(), t)
                    cpu_at_first = {pid: secs for pid, (_, secs) in cpu.items()}
                # the window ends at the last reading that saw the frames advance: the wall time and
                # the sim time of one instant. (Until 2026-12-22 every reading moved its end, also
                # after the last frame, while the launch shut down: the factor came out low by the
                # shutdown's 0.5-1 s.)
                if sim_at_end is None or t > sim_at_end[1]:
                    sim_at_end = (time.monotonic(), t)
                    cpu_at_end = {pid: secs for pid, (_, secs) in cpu.items()}
            time.sleep(0.5)
    finally:
        # a plant left running would hold the robots' UDP ports and the CPU for the next run
        stop_group(launch, timeout=30)
    result = {}
    try:
        result = json.load(open(os.path.join(out, "run_end.json")))
    except (OSError, ValueError):
        pass
    frames = frame_table(perf)
    wall = sim_at_end[0] - first[0]
    row = {
        "mode": mode,
        "why_ended": result.get("why", "?"),
        "workpieces": result.get("status", {}).get("done", 0),
        "sim_s": round(float(frames[-1, 0]), 2),
        "wall_s": round(wall, 1),
        "real_time_factor": round((sim_at_end[1] - first[1]) / wall, 2) if wall > 0 else 0,
        "frames": len(frames),
        "frame_ms_p50": round(percentile(frames[:, 1], 0.5), 3),
        "frame_ms_p99": round(percentile(frames[:, 1], 0.99), 3),
        "frame_ms_max": round(float(frames[:, 1].max()), 1),
        "overruns": int(frames[-1, 2]),
    }
    # the first second of sim time is the launch's: a dozen nodes start and connect on the two
    # cores at once; after it, what the plant costs
    warm = frames[frames[:, 0] > WARMUP_S]
    row["frame_ms_max_after_1s"] = round(float(warm[:, 1].max()), 1) if len(warm) else 0
    row["overruns_after_1s"] = int(warm[-1, 2] - warm[0, 2]) if len(warm) else 0
    # a cross-check of real_time_factor (read from the file while it grows, every 0.5 s), free mode
    # only: in realtime the frames sleep between them, and their sleeps are in no column
    row["real_time_factor_frames"] = loop_factor(perf) if mode != "realtime" else ""
    row.update(lockstep_waits(os.path.join(out, "events.jsonl")))
    by_name, timed = {}, {}
    for pid, (name, secs) in cpu.items():
        by_name[name] = by_name.get(name, 0.0) + secs
        timed[name] = timed.get(name, 0.0) + cpu_at_end.get(pid, 0.0) - cpu_at_first.get(pid, 0.0)
    total = sum(timed.values())
    row["emulator_core_share"] = round(timed.get("emulator", 0) / wall, 3) if wall > 0 else 0
    row["emulator_cpu_fraction"] = round(timed.get("emulator", 0) / total, 3) if total else 0
    # cpu_s: the process's whole life, start-up included; timed_cpu_s and core_share: in the timed
    # window only (from the first frame's reading to the last), what the plant's running costs
    cpu_rows = [{"mode": mode, "process": n, "cpu_s": round(s, 2), "timed_cpu_s": round(timed[n], 2),
                 "core_share": round(timed[n] / wall, 3) if wall > 0 else 0}
                for n, s in sorted(by_name.items(), key=lambda kv: -timed[kv[0]])]
    return row, cpu_rows, frames


def lockstep_waits(events):
    """Free mode: the wall time the frames waited for the motion controller and for the path
    followers (the emulator's lockstep_waited events), and the motion controller's hold a frame."""
    mc = followers = 0.0
    mc_frames = 0
    try:
        for line in open(events):
            if '"lockstep_waited"' not in line:
                continue
            e = json.loads(line)
            if e["client"].endswith("motion_controller"):
                mc, mc_frames = mc + e["seconds"], mc_frames + e["frames"]
            else:
                followers += e["seconds"]
    except (OSError, ValueError, KeyError):
        pass
    return {"waited_mc_s": round(mc, 2), "waited_followers_s": round(followers, 2),
            "mc_hold_ms": round(1e3 * mc / mc_frames, 3) if mc_frames else 0}


def less_disturbed(a, b):
    if a["mode"].startswith("free"):
        return a["real_time_factor"] > b["real_time_factor"]
    return (a["overruns"], a["frame_ms_p99"]) < (b["overruns"], b["frame_ms_p99"])


def plot(path, runs):
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for mode, (row, cpu_rows, frames) in runs.items():
        v = np.sort(frames[:, 1])
        ax[0].semilogx(v, np.linspace(0, 1, len(v)), label="%s (p99 %.2f ms)" % (mode, row["frame_ms_p99"]))
    ax[0].axvline(10.0, color="grey", ls=":", lw=0.8)
    ax[0].set_xlabel("frame time (ms); the 100 Hz budget is 10 ms")
    ax[0].set_ylabel("fraction of frames")
    ax[0].legend()
    ax[0].grid(True, which="both", alpha=0.3)
    modes = list(runs)
    names = []
    for m in modes:
        for r in runs[m][1][:8]:
            if r["process"] not in names:
                names.append(r["process"])
    width = 0.8 / len(modes)
    for i, m in enumerate(modes):
        share = {r["process"]: r["core_share"] for r in runs[m][1]}
        ax[1].bar(np.arange(len(names)) + i * width, [share.get(n, 0) for n in names], width,
                  label="%s (RTF %.1f)" % (m, runs[m][0]["real_time_factor"]))
    ax[1].set_xticks(np.arange(len(names)) + width * (len(modes) - 1) / 2)
    ax[1].set_xticklabels(names, rotation=35, ha="right", fontsize=8)
    ax[1].set_ylabel("share of one core over the run")
    ax[1].legend()
    fig.suptitle("demonstrator: frame times and CPU per process")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--modes", default="realtime,free",
                    help="of realtime, free, free_topic (free mode with the lockstep on /lockstep only)")
    ap.add_argument("--orders", default=os.path.join(ROOT, "models", "demonstrator", "orders", "short.yaml"))
    ap.add_argument("--max-sim-time", type=float, default=600)
    ap.add_argument("--runs", type=int, default=3, help="runs per mode, the modes taking turns; the least disturbed "
                    "is reported (free: the highest real-time factor; realtime: fewest overruns, then the lowest p99)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    workdir = os.path.join(a.out, "demonstrator_runs")  # every run's logs (roslaunch's, each node's)
    shutil.rmtree(workdir, ignore_errors=True)
    runs = {}
    for k in range(a.runs):
        for mode in a.modes.split(","):
            r = run(mode, os.path.abspath(a.orders), a.max_sim_time, workdir, k)
            print(json.dumps(dict(r[0], run=k + 1)), flush=True)
            if mode not in runs or less_disturbed(r[0], runs[mode][0]):
                runs[mode] = r
    for mode, (row, cpu_rows, _) in runs.items():
        row["runs"] = a.runs
        print("best %s:" % mode, json.dumps(row))
        for r in cpu_rows[:6]:
            print("   %-22s %6.1f s CPU while timed (%.1f s in all), %.2f of a core"
                  % (r["process"], r["timed_cpu_s"], r["cpu_s"], r["core_share"]))
    write_csv(os.path.join(a.out, "demonstrator.csv"), [r[0] for r in runs.values()])
    write_csv(os.path.join(a.out, "demonstrator_cpu.csv"), [c for r in runs.values() for c in r[1]])
    plot(os.path.join(a.out, "demonstrator.png"), runs)
    print("wrote demonstrator.csv, demonstrator_cpu.csv, demonstrator.png in", a.out, "(runs' logs in %s)" % workdir)


if __name__ == "__main__":
    main()
