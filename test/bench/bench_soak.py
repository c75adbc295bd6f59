#!/usr/bin/python3
"""Soak: does the emulator grow or slow over a long run? Two runs, each in free mode:

  churn         an entity spawner makes and removes entities for as long as it takes to spawn
                `--churn N` of them (default 100,000): 1,000 alive at a time, each for 1 s of sim time;
  demonstrator  the demonstrator plant with its production controllers (scripts/demo) for
                `--demo-sim-time S` of sim time (default 3600) on the shift order list.

For each: resident memory (VmRSS of the emulator) and the frame time (mean of perf.csv's
frame_wall_ms) over the second and the last tenth of the run (the first is the warm-up)
(and the memory curve in bench_out/soak_rss_<run>.csv), written to bench_out/soak.csv
with the growth in per cent (target: within 5 %). A benchmark, never a timed test.

  test/bench/bench_soak.py [--churn N] [--demo-sim-time S] [--skip-demo] [--smoke]
"""
import argparse
import csv
import os
import subprocess
import sys
import threading
import time

from benchlib import DEVEL_BIN, ROOT, write_csv

EMULATOR = os.path.join(DEVEL_BIN, "emulator", "emulator")


def rss_mb(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


class RssSampler(threading.Thread):
    """(wall s since start, MB) every `period` s while the process lives."""

    def __init__(self, pid_of, period=0.5):
        super().__init__(daemon=True)
        self.pid_of, self.period, self.samples, self.stop = pid_of, period, [], False

    def run(self):
        t0 = time.time()
        while not self.stop:
            pid = self.pid_of()
            mb = rss_mb(pid) if pid else None
            if mb is not None:
                self.samples.append((time.time() - t0, mb))
            time.sleep(self.period)


def frame_times(perf_csv):
    with open(perf_csv) as f:
        return [float(r["frame_wall_ms"]) for r in csv.DictReader(f)]


def tenths(values):
    """Means of the second and the last tenth: the first is the warm-up (the plant filling)."""
    n = max(1, len(values) // 10)
    return sum(values[n:2 * n]) / n, sum(values[-n:]) / n


def summary(out, name, sim_s, wall_s, rss, frames):
    # the whole memory curve too, to tell a leak (a slope) from a warm-up (a step)
    write_csv(os.path.join(out, "soak_rss_%s.csv" % name),
              [{"wall_s": round(t, 2), "rss_mb": round(mb, 2)} for t, mb in rss])
    mem0, mem1 = tenths([mb for _, mb in rss])
    f0, f1 = tenths(frames)
    return {"run": name, "sim_s": round(sim_s, 1), "wall_s": round(wall_s, 1), "frames": len(frames),
            "rss_start_mb": round(mem0, 1), "rss_end_mb": round(mem1, 1),
            "rss_growth_pct": round(100 * (mem1 / mem0 - 1), 2),
            "frame_ms_start": round(f0, 4), "frame_ms_end": round(f1, 4),
            "frame_growth_pct": round(100 * (f1 / f0 - 1), 2)}


def churn(n, out):
    scene = os.path.join(out, "churn.yaml")
    # about 1,000 a second for 1 s each: 1,000 alive at a time. Kinematic bodies: the churn of
    # entities (world, ray mirror, tf) is measured, not ODE's cost of piles of boxes
    with open(scene, "w") as f:
        f.write("scene: {name: churn, frame_rate: 100}\n"
                "entities:\n  - {name: floor, shapes: [{box: [20, 20, 0.1]}], pose: {xyz: [0, 0, -0.05]}}\n"
                "devices:\n" + "".join(
                    "  - {type: entity_spawner, name: s%d, pose: {xyz: [%d, %d, 0.3]}, "
                    "params: {rate: 100, lifetime: 1.0, "
                    "max_entities: 200, body: kinematic, size: [0.05, 0.05, 0.05]}}\n"
                    % (k, k % 5 * 2 - 4, k // 5 * 2 - 1)
                    for k in range(10)))
    sim = n / 760.0  # a spawner at 100 Hz makes one in a frame at most: about 77 a second
    run_dir = os.path.join(out, "churn")
    t0 = time.time()
    p = subprocess.Popen([EMULATOR, scene, "--no-ros", "--mode", "free", "--duration", str(sim), "--out", run_dir],
                         stderr=open(os.path.join(out, "churn.stderr"), "w"))
    sampler = RssSampler(lambda: p.pid, 0.2)
    sampler.start()
    p.wait()
    sampler.stop = True
    if p.returncode != 0:
        sys.exit("churn run failed (exit %d): see %s/churn.stderr" % (p.returncode, out))
    spawned = sum(1 for line in open(os.path.join(run_dir, "events.jsonl")) if '"event":"spawned"' in line)
    row = summary(out, "churn", sim, time.time() - t0, sampler.samples, frame_times(os.path.join(run_dir, "perf.csv")))
    row["entities_spawned"] = spawned
    return row


def demonstrator(sim_s, out):
    run_dir = os.path.join(out, "soak_demo")
    t0 = time.time()
    p = subprocess.Popen([os.path.join(ROOT, "scripts", "demo"), "--orders",
                          os.path.join(ROOT, "models", "demonstrator", "orders", "shift.yaml"),
                          "--max-sim-time", str(sim_s), "--out", run_dir],
                         stdout=open(os.path.join(out, "soak_demo.log"), "w"), stderr=subprocess.STDOUT)

    def emulator_pid():
        r = subprocess.run(["pgrep", "-f", "lib/emulator/emulator .*demonstrator"], capture_output=True, text=True)
        pids = [int(x) for x in r.stdout.split()]
        return pids[0] if pids else None

    sampler = RssSampler(emulator_pid, 1.0)
    sampler.start()
    p.wait()
    sampler.stop = True
    frames = frame_times(os.path.join(run_dir, "perf.csv"))
    return summary(out, "demonstrator", len(frames) / 100.0, time.time() - t0, sampler.samples, frames)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--churn", type=int, default=100000)
    ap.add_argument("--demo-sim-time", type=float, default=3600)
    ap.add_argument("--skip-demo", action="store_true")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    ap.add_argument("--smoke", action="store_true", help="seconds, not an hour: 5,000 entities, no demonstrator")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    if a.smoke:
        a.churn, a.skip_demo = 5000, True
    rows = [churn(a.churn, a.out)]
    if not a.skip_demo:
        rows.append(demonstrator(a.demo_sim_time, a.out))
    write_csv(os.path.join(a.out, "soak.csv"), rows)
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
