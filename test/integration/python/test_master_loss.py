"""Issue 14: a ROS master that restarts (or goes) under a running emulator. roscpp registers
once, so the emulator would run on unseen by the new master: it stops with exit 1 and a clear
message instead (a launch file's respawn then registers it again), and its logs are whole."""
import json
import os
import signal
import subprocess
import time

from conftest import EMULATOR_BIN, MODELS, free_port, start_master

EXAMPLE = os.path.join(MODELS, "example.yaml")


def emulator_env(tmp_path, port):
    env = dict(os.environ)
    env.update({"ROS_MASTER_URI": "http://127.0.0.1:%d" % port, "ROS_IP": "127.0.0.1", "ROS_HOSTNAME": "127.0.0.1",
                "ROS_HOME": str(tmp_path)})
    return env


def run_until_master_changes(tmp_path, restart):
    port = free_port()
    env = emulator_env(tmp_path, port)
    master = start_master(port, env)
    out = tmp_path / "out"
    emu = subprocess.Popen([EMULATOR_BIN, EXAMPLE, "--mode", "realtime", "--out", str(out)], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 30
        while time.time() < deadline and not (out / "perf.csv").exists():
            time.sleep(0.1)
        time.sleep(1.5)
        assert emu.poll() is None
        os.killpg(master.pid, signal.SIGKILL)
        master.wait(10)
        t_lost = time.time()
        if restart:
            time.sleep(0.5)
            master = start_master(port, env)
        _, err = emu.communicate(timeout=30)
        return emu.returncode, err, time.time() - t_lost, out
    finally:
        if emu.poll() is None:
            emu.kill()
        if master.poll() is None:
            os.killpg(master.pid, signal.SIGKILL)


def events_of(out):
    return [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]


def test_a_restarted_master_stops_the_emulator_with_a_clear_message(tmp_path):
    rc, err, took, out = run_until_master_changes(tmp_path, restart=True)
    assert rc == 1, err
    assert "restarted" in err and "so that a respawn registers it again" in err, err
    assert took < 10, "noticed after %.1f s" % took
    ev = events_of(out)
    assert any(e["event"] == "master_lost" for e in ev)
    assert ev[-1]["event"] == "stop"


def test_a_master_gone_for_good_stops_it_too(tmp_path):
    rc, err, took, out = run_until_master_changes(tmp_path, restart=False)
    assert rc == 1, err
    assert "has not answered for 5 s" in err, err
    assert took < 15, "noticed after %.1f s" % took
    assert events_of(out)[-1]["event"] == "stop"
