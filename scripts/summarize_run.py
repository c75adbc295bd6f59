#!/usr/bin/python3
"""The summary of a demonstrator run, from its output folder (the emulator's events.jsonl and
perf.csv, the run monitor's run_end.json): orders done and throughput per hour of sim time,
AGV utilization, robot cycle times, PnF stop occupancy and carriers filled, frame-time
statistics, and the faults injected with their downtime. Writes DIR/summary.json and
DIR/summary.txt.

  scripts/summarize_run.py DIR [--baseline DIR]   (a run of the same orders without faults: what they cost)
"""
import csv
import json
import os
import statistics
import sys

from emulator.event_log import fault_spans, read_events, where_workpieces_ended


def percentile(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, int(q * (len(v) - 1)))] if v else 0.0


def share_on(changes, t_end):
    """The share of [0, t_end] a state was on, from its changes [(t, on), ...] in time order
    (off at the start)."""
    on, since, total = False, 0.0, 0.0
    for t, now in changes:
        if on and not now:
            total += t - since
        if now and not on:
            since = t
        on = now
    if on:
        total += t_end - since
    return round(total / t_end, 3) if t_end else 0.0


def run_end_time(out):
    perf = list(csv.DictReader(open(os.path.join(out, "perf.csv"))))
    return float(perf[-1]["sim_time"]) if perf else 0.0


def main(out, baseline=None):
    events = read_events(os.path.join(out, "events.jsonl"))
    perf = list(csv.DictReader(open(os.path.join(out, "perf.csv"))))
    end = (json.load(open(os.path.join(out, "run_end.json"))) if os.path.exists(os.path.join(out, "run_end.json"))
           else {})
    t_end = float(perf[-1]["sim_time"]) if perf else 0.0
    # AGVs: busy whenever not docked in a buffer area
    agvs = sorted({e["device"] for e in events if e["device"].startswith("agv_")})
    util = {a: share_on([(e["t"], not e.get("region", "").startswith("buffer")) for e in events
                         if e["device"] == a and e["event"] == "docked"], t_end) for a in agvs}
    # robots: grasp to release, and release to the next grasp
    robots = sorted({e["device"] for e in events if e["event"] == "grasp"})
    cycles = {}
    for r in robots:
        g = [e["t"] for e in events if e["device"] == r and e["event"] == "grasp"]
        rel = [e["t"] for e in events if e["device"] == r and e["event"] == "release"]
        holds = [b - a for a, b in zip(g, rel) if b >= a]
        cycle = [b - a for a, b in zip(g, g[1:])]
        cycles[r] = {"picks": len(g), "hold_s_mean": round(statistics.mean(holds), 2) if holds else None,
                     "cycle_s_mean": round(statistics.mean(cycle), 2) if cycle else None}
    # PnF: carriers let go per stop; how much of the time a carrier stood at each loading place
    # (its presence sensor); carriers that ended with a workpiece on them
    stops = sorted({e["device"] for e in events if e["event"] == "release_one"})
    pnf = {s: len([e for e in events if e["device"] == s and e["event"] == "release_one"]) for s in stops}
    sensors = sorted({e["device"] for e in events if e["event"] == "presence" and e["device"].startswith("pnf")})
    occupancy = {s: share_on([(e["t"], bool(e["value"])) for e in events
                              if e["device"] == s and e["event"] == "presence"], t_end)
                 for s in sensors}
    filled = len({o.split("/")[1] for o in where_workpieces_ended(events).values()
                  if o.startswith("pnf/") and "/carrier" in o})
    done = end.get("status", {}).get("done", None)
    frames = [float(r["frame_wall_ms"]) for r in perf]
    summary = {
        "end": end.get("why", "unknown"), "sim_time_s": round(t_end, 2),
        "orders": end.get("status", {}),
        "throughput_per_hour": round(3600.0 * done / t_end, 1) if done and t_end else 0.0,
        "agv_utilization": util, "robots": cycles, "pnf_releases": pnf, "pnf_occupancy": occupancy,
        "carriers_filled": filled,
        "collisions": {"agv_bumper": len([e for e in events if e["event"] == "bumper" and e.get("value")]),
                       "robot_links": len([e for e in events if e["event"] == "collision"])},
        "protective_stops": len([e for e in events if e["event"] == "protective_stop"]),
        "frame_ms": {"p50": round(percentile(frames, 0.5), 3), "p99": round(percentile(frames, 0.99), 3),
                     "max": round(max(frames), 3) if frames else 0.0},
        "overruns": int(perf[-1]["overruns"]) if perf else 0, "frames": len(perf),
        # what was broken on purpose, and for how long (a fault still on at the end: to the end)
        "faults": [dict(f, lasted=round(f["lasted"] if f["lasted"] is not None else t_end - f["begin"], 3))
                   for f in fault_spans(events)],
    }
    lines = ["Demonstrator run: %s after %.1f s of sim time" % (summary["end"], t_end),
             "orders: %s" % json.dumps(summary["orders"]),
             "throughput: %.1f workpieces per hour of sim time" % summary["throughput_per_hour"],
             "AGV utilization: " + ", ".join("%s %.0f%%" % (a, 100 * u) for a, u in util.items()),
             "robots: " + "; ".join("%s %d picks, held %ss, cycle %ss"
                                    % (r, c["picks"], c["hold_s_mean"], c["cycle_s_mean"])
                                    for r, c in cycles.items()),
             "PnF carriers let go: " + ", ".join("%s %d" % kv for kv in pnf.items())
             + "; carriers filled: %d" % filled,
             "PnF occupancy (a carrier at the loading place): "
             + ", ".join("%s %.0f%%" % (k, 100 * v) for k, v in occupancy.items()),
             "collisions: AGV bumpers %d, robot links %d; protective stops %d" % (
                 summary["collisions"]["agv_bumper"], summary["collisions"]["robot_links"],
                 summary["protective_stops"]),
             "frame time: p50 %.3f ms, p99 %.3f ms, max %.1f ms; %d overruns in %d frames" % (
                 summary["frame_ms"]["p50"], summary["frame_ms"]["p99"], summary["frame_ms"]["max"],
                 summary["overruns"], len(perf))]
    downtime = sum(f["lasted"] for f in summary["faults"])
    lines.append("faults: %d, %.1f s of downtime in all" % (len(summary["faults"]), downtime))
    if baseline:  # the same orders without the faults: what they cost the run
        summary["fault_cost_s"] = round(t_end - run_end_time(baseline), 2)
        lines.append("the faults cost %.1f s of sim time against the run in %s" % (summary["fault_cost_s"], baseline))
    for f in summary["faults"]:
        lines.append("  %s %s (%s) from %.1f s %s: %.1f s" % (
            f["device"], f["fault"], f["source"], f["begin"],
            "to %.1f s, %s" % (f["end"], f["why"]) if f["end"] is not None else "to the end", f["lasted"]))
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    with open(os.path.join(out, "summary.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    if len(sys.argv) not in (2, 4) or (len(sys.argv) == 4 and sys.argv[2] != "--baseline"):
        sys.exit("usage: scripts/summarize_run.py DIR [--baseline DIR_OF_A_RUN_WITHOUT_FAULTS]")
    main(sys.argv[1], sys.argv[3] if len(sys.argv) == 4 else None)
