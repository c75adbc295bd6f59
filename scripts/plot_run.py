#!/usr/bin/python3
"""Pictures and a summary of one emulator run: reads OUT/perf.csv and OUT/events.jsonl, writes
OUT/frame_time.png, OUT/events.png and OUT/summary.txt (+ summary.json).

usage: scripts/plot_run.py OUT_DIR
"""
import collections
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def percentile(sorted_values, q):
    if not sorted_values:
        return 0.0
    i = min(len(sorted_values) - 1, max(0, int(round(q / 100.0 * (len(sorted_values) - 1)))))
    return sorted_values[i]


def main(out):
    rows = list(csv.DictReader(open(os.path.join(out, "perf.csv"))))
    events = [json.loads(line) for line in open(os.path.join(out, "events.jsonl")) if line.strip()]
    t = [float(r["sim_time"]) for r in rows]
    ms = [float(r["frame_wall_ms"]) for r in rows]
    ents = [int(r["entities"]) for r in rows]

    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax[0].plot(t, ms, lw=0.6)
    ax[0].set_ylabel("frame wall time (ms)")
    ax[0].set_title("emulator frame cost over the run")
    ax[1].plot(t, ents, lw=1.0, color="tab:green")
    ax[1].set_ylabel("entities")
    ax[1].set_xlabel("sim time (s)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "frame_time.png"), dpi=110)
    plt.close(fig)

    by_device = collections.defaultdict(list)
    for e in events:
        by_device[e["device"]].append(e)
    fig, ax = plt.subplots(figsize=(9, 0.6 + 0.5 * max(1, len(by_device))))
    for i, (dev, evs) in enumerate(sorted(by_device.items())):
        ax.scatter([e["t"] for e in evs], [i] * len(evs), s=12)
    ax.set_yticks(range(len(by_device)))
    ax.set_yticklabels(sorted(by_device))
    ax.set_xlabel("sim time (s)")
    ax.set_title("device events")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "events.png"), dpi=110)
    plt.close(fig)

    s = sorted(ms)
    summary = {
        "frames": len(rows),
        "sim_time_s": t[-1] if t else 0.0,
        "frame_ms_p50": percentile(s, 50),
        "frame_ms_p99": percentile(s, 99),
        "frame_ms_max": s[-1] if s else 0.0,
        "overruns": int(rows[-1]["overruns"]) if rows else 0,
        "events": len(events),
        "events_by_kind": dict(collections.Counter(e["event"] for e in events)),
        "faulted_devices": sorted({e["device"] for e in events if e["event"] == "device_fault"}),
    }
    json.dump(summary, open(os.path.join(out, "summary.json"), "w"), indent=2)
    with open(os.path.join(out, "summary.txt"), "w") as f:
        for k, v in summary.items():
            f.write("%-16s %s\n" % (k, v))
    sys.stdout.write(open(os.path.join(out, "summary.txt")).read())


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
