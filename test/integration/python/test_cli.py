"""The emulator binary without ROS: help, device listing, scene errors, missing master,
determinism, and logs that survive SIGTERM."""
import json
import os
import signal
import subprocess
import time

import pytest

from conftest import EMULATOR_BIN, MODELS, free_port

EXAMPLE = os.path.join(MODELS, "example.yaml")


def run(*args, env=None, timeout=120):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run([EMULATOR_BIN, *args], capture_output=True, text=True, timeout=timeout, env=e)


def test_help_and_bad_options():
    r = run("--help")
    assert r.returncode == 0 and "usage: rosrun emulator emulator SCENE" in r.stdout
    r = run(EXAMPLE, "--mode", "turbo")
    assert r.returncode == 2 and "--mode: 'turbo' is not realtime, free or step" in r.stderr
    r = run(EXAMPLE, "--frobnicate")
    assert r.returncode == 2 and "unknown option --frobnicate" in r.stderr
    r = run()
    assert r.returncode == 2 and "no scene file given" in r.stderr


def test_the_sim_priority_is_checked_and_the_frames_run_at_it(tmp_path):
    r = run(EXAMPLE, "--no-ros", "--mode", "free", "--sim-priority", "10")
    assert r.returncode == 2 and "--sim-priority is for realtime mode" in r.stderr, r.stderr
    for bad in ("100", "-1", "2.5", "many"):
        r = run(EXAMPLE, "--no-ros", "--sim-priority", bad)
        assert r.returncode == 2 and "--sim-priority" in r.stderr, (bad, r.stderr)
    # the sim thread (the process's main thread) at SCHED_FIFO 10 while it runs; the threads it
    # starts while running (a camera's renders) go back to normal, by the same helper
    p = subprocess.Popen([EMULATOR_BIN, EXAMPLE, "--no-ros", "--mode", "realtime", "--sim-priority", "10",
                          "--duration", "3"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(1.5)
        stat = open("/proc/%d/stat" % p.pid).read().rsplit(")", 1)[1].split()
        policy, priority = int(stat[38]), int(stat[37])  # fields 41 and 40 of proc(5)
    finally:
        _, err = p.communicate(timeout=30)
    if os.geteuid() != 0:
        assert "cannot run at SCHED_FIFO" in err, err
        pytest.skip("not root: SCHED_FIFO refused, as said")
    assert p.returncode == 0 and "frames at SCHED_FIFO priority 10" in err, err
    assert policy == 1 and priority == 10, (policy, priority)  # SCHED_FIFO, rt_priority


def test_list_devices_shows_every_type_with_parameters():
    r = run("--list-devices")
    assert r.returncode == 0, r.stderr
    assert "presence_sensor  -  box sensing volume" in r.stdout
    assert "entity_spawner  -  spawns entities" in r.stdout
    for param in ("size", "filter_tag", "ignore", "rate", "lifetime", "max_entities"):
        assert "    " + param + " " in r.stdout


def test_scene_errors_name_file_line_device_and_key(tmp_path):
    scene = tmp_path / "bad.yaml"
    scene.write_text("devices:\n  - type: presence_sensor\n    name: s1\n    params:\n      sise: [1, 1, 1]\n")
    r = run(str(scene), "--no-ros")
    assert r.returncode == 2
    assert "%s:5: device 's1': parameter 'sise': unknown parameter" % scene in r.stderr
    scene.write_text("devices:\n  - {type: conveyer, name: c}\n")
    r = run(str(scene), "--no-ros")
    assert r.returncode == 2 and "%s:2: device 'c': unknown device type 'conveyer'" % scene in r.stderr
    r = run(str(tmp_path / "missing.yaml"), "--no-ros")
    assert r.returncode == 2 and "missing.yaml: scene file not found" in r.stderr


def test_no_master_is_a_clear_error():
    # a port nobody listens on, on loopback
    r = run(EXAMPLE, env={"ROS_MASTER_URI": "http://127.0.0.1:1", "ROS_IP": "127.0.0.1"}, timeout=60)
    assert r.returncode == 1
    assert "no ROS master is reachable at http://127.0.0.1:1" in r.stderr
    assert "--start-master" in r.stderr


def test_same_seed_same_event_log(tmp_path):
    logs = []
    for i in range(2):
        out = tmp_path / ("run%d" % i)
        r = run(EXAMPLE, "--no-ros", "--mode", "free", "--duration", "8", "--seed", "7", "--out", str(out))
        assert r.returncode == 0, r.stderr
        logs.append((out / "events.jsonl").read_text())
    assert logs[0] == logs[1]
    events = [json.loads(line) for line in logs[0].splitlines()]
    assert events[0]["event"] == "start" and events[0]["seed"] == 7
    assert sum(1 for e in events if e["event"] == "presence") >= 6
    assert events[-1] == {"t": 8, "frame": 800, "device": "emulator", "event": "stop", "frames": 800, "overruns": 0}


def test_sigterm_leaves_complete_logs(tmp_path):
    out = tmp_path / "out"
    started = time.time()
    p = subprocess.Popen([EMULATOR_BIN, EXAMPLE, "--no-ros", "--mode", "realtime", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 30
    while time.time() < deadline and not (out / "perf.csv").exists():
        time.sleep(0.1)
    time.sleep(1.0)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=30)
    assert p.returncode == 0, err
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    assert events[-1]["event"] == "stop"
    rows = (out / "perf.csv").read_text().splitlines()
    assert rows[0] == ("frame,sim_time,frame_wall_ms,frame_cpu_ms,overruns,entities,moving_entities,moved_entities,"
                       "devices,physics_ms,wait_ms")
    assert len(rows) - 1 == events[-1]["frames"]  # one row per frame, none lost
    # realtime at 100 Hz: a frame of this small scene waits most of its 10 ms for its schedule,
    # and the waits and the frames together never take longer than the run
    waits = sorted(float(r.split(",")[10]) for r in rows[2:])
    frames = [float(r.split(",")[2]) for r in rows[2:]]
    assert waits[len(waits) // 2] > 1.0, waits[len(waits) // 2]
    assert (sum(waits) + sum(frames)) / 1e3 < time.time() - started


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_a_signal_at_any_moment_leaves_only_complete_lines(tmp_path, sig):
    """Issue 14: killed mid-run, even by SIGKILL, the logs hold whole lines only (a busy free-mode
    run writes thousands of lines a second, so the kill lands in the middle of the writing)."""
    for k, delay in enumerate([0.7, 1.3, 2.1]):
        out = tmp_path / ("out%d" % k)
        p = subprocess.Popen([EMULATOR_BIN, EXAMPLE, "--no-ros", "--mode", "free", "--out", str(out)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        # the delay counts from the run's start (its logs open), not the process's: a loaded
        # machine took more than the first delay to load the plugins and the scene
        started = time.monotonic()
        while not (out / "perf.csv").exists() and time.monotonic() - started < 30 and p.poll() is None:
            time.sleep(0.01)
        time.sleep(delay)
        p.send_signal(sig)
        p.wait(30)
        text = (out / "events.jsonl").read_text()
        assert text == "" or text.endswith("\n")
        for line in text.splitlines():
            json.loads(line)
        perf = (out / "perf.csv").read_text()
        assert perf.endswith("\n")
        rows = perf.splitlines()
        width = len(rows[0].split(","))
        assert width == 11, rows[0]
        for row in rows[1:]:
            assert len(row.split(",")) == width, row


def test_start_master_starts_one_on_loopback_and_stops_it(tmp_path):
    port = free_port()
    env = {"ROS_MASTER_URI": "http://127.0.0.1:%d" % port, "ROS_IP": "127.0.0.1", "ROS_HOME": str(tmp_path)}
    r = run(EXAMPLE, "--start-master", "--mode", "free", "--duration", "2", "--out", str(tmp_path / "o"), env=env,
            timeout=90)
    assert r.returncode == 0, r.stderr
    assert "started a ROS master at http://127.0.0.1:%d" % port in r.stderr
    # it is gone again: a second run without --start-master finds none
    r = run(EXAMPLE, "--duration", "1", env=env, timeout=60)
    assert r.returncode == 1 and "no ROS master is reachable" in r.stderr


def test_a_broken_native_plugin_fails_alone(tmp_path):
    (tmp_path / "libbroken_device.so").write_bytes(b"this is not an ELF file")
    r = run("--list-devices", env={"EMULATOR_PLUGIN_PATH": str(tmp_path)})
    assert r.returncode == 0, r.stderr
    assert "presence_sensor  -  " in r.stdout  # the others load
    assert "Plugins that failed to load (1):" in r.stdout
    assert str(tmp_path / "libbroken_device.so") + ":" in r.stdout


def test_a_fault_plan_is_added_to_the_scene_and_checked_with_its_line(tmp_path):
    plan = tmp_path / "plan.yaml"
    plan.write_text("faults:\n  - {at: 0.5, device: bin_sensor, fault: stuck_on, duration: 0.3}\n")
    out = tmp_path / "out"
    r = run(EXAMPLE, "--no-ros", "--mode", "free", "--duration", "1", "--faults", str(plan), "--out", str(out))
    assert r.returncode == 0, r.stderr
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    said = [(e["event"], e["t"]) for e in events if e["event"].startswith("fault_")]
    assert said == [("fault_begin", 0.5), ("fault_end", 0.8)], said
    # a device or fault the scene does not have, a key a plan does not take, a plan that is not there
    plan.write_text("faults:\n  - {at: 1, device: bin_sensor, fault: melted}\n")
    r = run(EXAMPLE, "--no-ros", "--faults", str(plan))
    why = "%s:2: fault: device 'bin_sensor' (presence_sensor) has no fault 'melted'" % plan
    assert r.returncode == 2 and why in r.stderr, r.stderr
    plan.write_text("faults: []\ndevices: []\n")
    r = run(EXAMPLE, "--no-ros", "--faults", str(plan))
    assert r.returncode == 2 and "unknown key 'devices'" in r.stderr, r.stderr
    r = run(EXAMPLE, "--no-ros", "--faults", str(tmp_path / "none.yaml"))
    assert r.returncode == 2 and "cannot read the fault plan" in r.stderr, r.stderr
