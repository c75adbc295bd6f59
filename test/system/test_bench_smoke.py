"""The benchmarks' smoke modes: each runs for seconds and must produce its CSV, so that a
benchmark broken by a change (a scene it generates that the loader now refuses, a column it
reads that the perf log renamed) fails here instead of on the day it is needed. No timing is
asserted: these machines are shared."""
import csv
import json
import os
import subprocess
import sys

import pytest

# With pytest-xdist (scripts/test runs two workers), the benchmarks' smoke runs and the distributed
# demonstrator take turns on one: they start plants with the demonstrator's fixed robot ports, and
# network namespaces of fixed names.
pytestmark = pytest.mark.xdist_group("plant")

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


def rows_of(path):
    return list(csv.DictReader(open(path)))


def test_the_conveyor_benchmark_runs(tmp_path):
    run("bench_conveyor.py", tmp_path, "--smoke")
    rows = rows_of(tmp_path / "conveyor.csv")
    assert [(int(r["trolleys"]), int(r["carriers"])) for r in rows] == [(10, 0), (100, 0), (10, 1), (100, 1)]


def test_the_workpiece_benchmark_runs(tmp_path):
    run("bench_workpieces.py", tmp_path, "--smoke", "--skip-vision")
    modes = {(r["experiment"], r["mode"]) for r in rows_of(tmp_path / "workpieces.csv")}
    assert ("resting", "all_dynamic_awake") in modes and ("frozen_plus_20_moving", "pool") in modes


def test_the_core_frame_benchmark_runs(tmp_path):
    run("run_benchmarks.py", tmp_path, "--quick", "--skip-tf")
    assert rows_of(tmp_path / "core_frame.csv")


def test_the_planner_benchmark_runs(tmp_path):
    run("bench_planner.py", tmp_path, "--plans", "5")
    assert len(rows_of(tmp_path / "planner.csv")) >= 5


def test_the_robot_benchmark_runs(tmp_path):
    run("bench_robots.py", tmp_path, "--counts", "1,2", "--seconds", "2", "--runs", "1", "--links", "compiled,python")
    rows = rows_of(tmp_path / "robots.csv")
    # the compiled links and the Python reference, both driving the arms
    assert [(int(r["robots"]), r["links"]) for r in rows] == [(n, k) for n in (1, 2) for k in ("compiled", "python")]
    assert all(int(r["failed_moves"]) == 0 and int(r["moves_done"]) > 0 for r in rows), rows
    assert all(0 < float(r["cycle_rate_hz"]) <= 130 for r in rows), rows
    # every command's frame is accounted for (the states name the frame that applied it)
    assert all(r["clock"] == "stream+0" and int(r["commands_measured"]) > 0 for r in rows), rows
    assert sorted(os.listdir(tmp_path / "robots_logs")) == ["robots_1.stderr", "robots_2.stderr"]


def test_the_soak_and_statics_benchmarks_run(tmp_path):
    run("bench_soak.py", tmp_path, "--smoke")
    assert rows_of(tmp_path / "soak.csv")
    run("bench_statics.py", tmp_path, "--smoke")
    assert [int(r["statics"]) for r in rows_of(tmp_path / "statics.csv")] == [1000, 5000]


def test_the_demonstrator_benchmark_runs(tmp_path):
    run("bench_demonstrator.py", tmp_path, "--modes", "free", "--max-sim-time", "20", "--runs", "1")
    (row,) = rows_of(tmp_path / "demonstrator.csv")
    assert row["mode"] == "free" and float(row["sim_s"]) >= 20 and float(row["real_time_factor"]) > 0
    assert "emulator" in {r["process"] for r in rows_of(tmp_path / "demonstrator_cpu.csv")}
    assert (tmp_path / "demonstrator_runs" / "free_1" / "roslaunch.log").exists()  # its logs kept
    perf = rows_of(tmp_path / "demonstrator_runs" / "free_1" / "perf.csv")
    assert int(row["overruns"]) == int(perf[-1]["overruns"]) and int(row["frames"]) == len(perf)
    # the lockstep's account is read: the row says what the run's own lockstep_waited events say
    waited = [json.loads(line) for line in open(tmp_path / "demonstrator_runs" / "free_1" / "events.jsonl")
              if '"lockstep_waited"' in line]
    (mc,) = [e for e in waited if e["client"].endswith("motion_controller")]
    assert float(row["waited_mc_s"]) == round(mc["seconds"], 2)
    assert float(row["mc_hold_ms"]) == (round(1e3 * mc["seconds"] / mc["frames"], 3) if mc["frames"] else 0)
    assert float(row["waited_followers_s"]) == round(sum(e["seconds"] for e in waited if e is not mc), 2)


def test_the_demonstrator_benchmark_reads_perf_csv_by_its_columns_names(tmp_path):
    # a column read by its number once reported the last frame's CPU time as the run's overruns
    sys.path.insert(0, BENCH)
    from bench_demonstrator import frame_table
    perf = tmp_path / "perf.csv"
    perf.write_text("frame,sim_time,frame_wall_ms,frame_cpu_ms,overruns,entities\n"
                    "1,0.01,1.5,3.9,0,10\n2,0.02,12.5,13.9,1,10\n3,0.03,2.5,4.9,1,10\n")
    t = frame_table(str(perf))
    assert t[:, 0].tolist() == [0.01, 0.02, 0.03] and t[:, 1].tolist() == [1.5, 12.5, 2.5]
    assert t[-1, 2] == 1


def test_the_modbus_benchmark_runs(tmp_path):
    run("bench_modbus.py", tmp_path, "--smoke")
    rows = rows_of(tmp_path / "modbus.csv")
    assert [r["way"] for r in rows] == ["no server", "server, no client", "client at 100 Hz"]
    assert all(int(r["frames"]) > 100 for r in rows), rows
    (client,) = rows_of(tmp_path / "modbus_client.csv")
    assert int(client["requests"]) > 50  # the client read all the while
    assert len(os.listdir(tmp_path / "modbus_logs")) == 3


def test_the_rtde_benchmark_runs(tmp_path):
    run("bench_rtde.py", tmp_path, "--smoke")
    rows = rows_of(tmp_path / "rtde.csv")
    assert [r["way"] for r in rows] == ["no RTDE", "RTDE, no client", "ur_rtde at 500 Hz"]
    assert all(int(r["frames"]) > 100 for r in rows), rows
    assert float(rows[2]["client_saw_sim_s"]) > 0.5  # the client read all the while
    assert len(os.listdir(tmp_path / "rtde_logs")) == 3


def test_the_laser_benchmark_runs(tmp_path):
    run("bench_laser.py", tmp_path, "--smoke")
    rows = rows_of(tmp_path / "laser.csv")
    assert [r["way"] for r in rows] == ["no scanners", "541 beams at 10 Hz", "the same, phases staggered"]
    assert all(int(r["frames"]) > 100 for r in rows), rows
    assert float(rows[1]["ns_per_beam"]) > 0  # the scanners did cast their beams
    assert len(os.listdir(tmp_path / "laser_logs")) == 3


def test_the_experiments_command_writes_its_folder(tmp_path):
    p = subprocess.run(["/usr/bin/python3", os.path.join(BENCH, "experiments.py"), "--smoke", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    for f in ("agv_growth.csv", "agv.csv", "fig7_agvs.png", "feeder_flow.csv", "feeder_barrier.csv", "fig8_feeder.png",
              "robots.csv", "fig9_robots.png", "summary.md"):
        assert (tmp_path / f).exists(), f
    # the fleet grew until the threshold or the plan's end; each count larger than the last
    counts = [int(r["agvs"]) for r in rows_of(tmp_path / "agv.csv")]
    assert counts == sorted(counts) and counts[0] == 1
    # the paper's way: one run, the AGVs added while it ran, each count timed on frames of its own
    grown = rows_of(tmp_path / "agv_growth.csv")
    assert [int(r["agvs"]) for r in grown] == [1, 10, 100]
    assert all(int(r["frames"]) >= 50 and float(r["moving_share"]) > 0.5 for r in grown), grown
    robots = rows_of(tmp_path / "robots.csv")
    assert [int(r["robots"]) for r in robots] == [1, 2]
    assert all(int(r["failed_moves"]) == 0 and 0 < float(r["controller_cpu_share"]) for r in robots), robots
    assert os.listdir(tmp_path / "feeder_logs")
    assert "6.2 Remote robots" in (tmp_path / "summary.md").read_text()


def test_the_feeder_comparison_runs_the_emulator_against_plain_ode(tmp_path):
    p = subprocess.run(["/usr/bin/python3", os.path.join(BENCH, "feeder", "compare.py"), "--engines", "emulator,ode",
                        "--counts", "10", "--variants", "free,barrier", "--runs", "1", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    rows = {(r["engine"], r["variant"]): r for r in rows_of(tmp_path / "feeder_compare.csv")}
    assert set(rows) == {(e, v) for e in ("emulator", "ode") for v in ("free", "barrier")}
    for v in ("free", "barrier"):
        emu, ode = rows[("emulator", v)], rows[("ode", v)]
        # one scene: the plain-ODE program is the emulator's feeder, so its rings move the same
        assert abs(float(emu["forward_speed"]) - float(ode["forward_speed"])) <= 0.05 * float(ode["forward_speed"])
        assert int(emu["on_plate_end"]) == int(ode["on_plate_end"]) == 10
        for r in (emu, ode):  # the physics steps alone are part of the whole frames
            assert 0 < float(r["steps_ms_per_step"]) <= float(r["ms_per_step"])
    assert "emulator/ode cost" in (tmp_path / "feeder_compare.txt").read_text()
