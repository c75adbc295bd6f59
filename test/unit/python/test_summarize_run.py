"""The demonstrator's run summary (scripts/summarize_run.py) from a made-up output folder whose
numbers are known: AGV utilization, PnF occupancy, carriers filled, throughput, frame times."""
import importlib.util
import json
import os

from conftest import ROOT

spec = importlib.util.spec_from_file_location("summarize_run", os.path.join(ROOT, "scripts", "summarize_run.py"))
summarize_run = importlib.util.module_from_spec(spec)
spec.loader.exec_module(summarize_run)


def test_share_on_counts_the_time_a_state_was_on():
    assert summarize_run.share_on([], 10.0) == 0.0
    assert summarize_run.share_on([(2.0, True), (5.0, False)], 10.0) == 0.3
    assert summarize_run.share_on([(2.0, True), (3.0, True), (8.0, False), (9.0, True)], 10.0) == 0.7  # on till the end


def test_the_summary_of_a_known_run(tmp_path, capsys):
    ev = [
        {"t": 0.0, "device": "agv_1", "event": "docked", "region": "buffer_1"},
        {"t": 10.0, "device": "agv_1", "event": "docked", "region": "task_1"},       # busy from here
        {"t": 40.0, "device": "agv_1", "event": "docked", "region": "buffer_2"},     # to here: 30 of 100 s
        {"t": 20.0, "device": "pnf_sensor_1", "event": "presence", "value": True, "trolley": "trolley_0"},
        {"t": 70.0, "device": "pnf_sensor_1", "event": "presence", "value": False, "trolley": "trolley_0"},
        {"t": 30.0, "device": "workpieces", "event": "frozen", "workpiece": 1, "onto": "pnf/trolley_0/carrier/hook_1"},
        {"t": 31.0, "device": "workpieces", "event": "frozen", "workpiece": 2, "onto": "agv_1"},
        {"t": 60.0, "device": "pnf_stop_1", "event": "release_one", "trolley": "trolley_0"},
    ]
    ev.sort(key=lambda e: e["t"])
    (tmp_path / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in ev))
    rows = ["frame,sim_time,frame_wall_ms,overruns,entities,moving_entities,devices"]
    rows += ["%d,%.2f,%.1f,%d,1,1,1" % (k, k * 1.0, 20.0 if k == 100 else 1.0, 1 if k == 100 else 0)
             for k in range(1, 101)]
    (tmp_path / "perf.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "run_end.json").write_text(json.dumps({"why": "orders done", "status": {"total": 2, "done": 2}}))
    summarize_run.main(str(tmp_path))
    s = json.load(open(tmp_path / "summary.json"))
    assert s["sim_time_s"] == 100.0
    assert s["agv_utilization"] == {"agv_1": 0.3}
    assert s["pnf_occupancy"] == {"pnf_sensor_1": 0.5}
    assert s["pnf_releases"] == {"pnf_stop_1": 1}
    assert s["carriers_filled"] == 1
    assert s["throughput_per_hour"] == 72.0
    assert s["frame_ms"]["max"] == 20.0 and s["overruns"] == 1 and s["frames"] == 100
    assert "PnF occupancy (a carrier at the loading place): pnf_sensor_1 50%" in open(tmp_path / "summary.txt").read()
