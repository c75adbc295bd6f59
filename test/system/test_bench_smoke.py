"""The benchmarks' smoke modes: each runs for seconds and must produce its CSV, so that a
benchmark broken by a change (a scene it generates that the loader now refuses, a column it
reads that the perf log renamed) fails here instead of on the day it is needed. No timing is
asserted: these machines are shared."""
import csv
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BENCH = os.path.join(ROOT, "test", "bench")


def run(script, out, *args):
    p = subprocess.run(["/usr/bin/python3", os.path.join(BENCH, script), "--out", str(out), *args],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    return p


def test_the_agv_fleet_benchmark_runs_and_reports_who_moved(tmp_path):
    run("bench_agv.py", tmp_path, "--smoke")
    rows = list(csv.DictReader(open(tmp_path / "agv.csv")))
    assert [int(r["agvs"]) for r in rows] == [1, 10, 100]
    for r in rows:
        assert 0.0 <= float(r["moving_share"]) <= 1.0
        assert float(r["frame_ms_median"]) <= float(r["frame_ms_p99"]) <= float(r["frame_ms_max"])
    # wandering AGVs move: a fleet that stood still would be timed doing nothing
    assert float(rows[-1]["moving_share"]) > 0.5
    assert (tmp_path / "agv.png").exists()
    assert sorted(os.listdir(tmp_path / "agv_logs")) == ["agv_1.stderr", "agv_10.stderr", "agv_100.stderr"]
