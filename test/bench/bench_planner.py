#!/usr/bin/python3
"""The AGV planner's plan time on a 50 x 30 m factory floor with 200 obstacles (5 cm grid),
random start and goal poses in free space; p50 and p99, omnidirectional (SE2) and differential
(Reeds-Shepp) AGVs.

  test/bench/bench_planner.py [--out DIR] [--plans N]

Writes planner.csv (one row per plan) and planner.png (the distributions). Measures only.
"""
import argparse
import os
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from benchlib import percentile, write_csv  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BENCH = os.path.join(ROOT, "catkin_ws", "devel", "lib", "agv_navigation", "bench_planner")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench_out"))
    ap.add_argument("--plans", type=int, default=200)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for kind, flag in (("omni_se2", "0"), ("differential_reeds_shepp", "1")):
        out = subprocess.run([BENCH, str(a.plans), "1", flag], capture_output=True, text=True, check=True,
                             timeout=3600).stdout
        for line in out.split():
            ok, ms, length = line.split(",")
            rows.append({"kind": kind, "ok": int(ok), "ms": float(ms), "path_m": float(length)})
        ms = [r["ms"] for r in rows if r["kind"] == kind]
        ok = sum(r["ok"] for r in rows if r["kind"] == kind)
        print("%-26s %d plans, %d found: p50 %.1f ms, p99 %.1f ms, max %.1f ms"
              % (kind, len(ms), ok, percentile(ms, 0.5), percentile(ms, 0.99), max(ms)))
    write_csv(os.path.join(a.out, "planner.csv"), rows)
    fig, ax = plt.subplots(figsize=(7, 4))
    for kind in ("omni_se2", "differential_reeds_shepp"):
        ax.hist([r["ms"] for r in rows if r["kind"] == kind], bins=40, alpha=0.6, label=kind.replace("_", " "))
    ax.set_xlabel("plan time (ms), 50 x 30 m, 200 obstacles")
    ax.set_ylabel("plans")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "planner.png"), dpi=110)


if __name__ == "__main__":
    main()
