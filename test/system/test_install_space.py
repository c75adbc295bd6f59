"""The install space runs: `catkin_make install`, then, in an environment with nothing but
install/setup.bash sourced, `rosrun emulator emulator` lists every device type from the install
space (plugins beside the node, Python devices in share/emulator_python_devices) and runs the
installed example scene, and motion control imports its compiled kinematics from there."""
import json
import os
import subprocess

from conftest import ROOT

INSTALL = os.path.join(ROOT, "catkin_ws", "install")


def clean_bash(script, timeout):
    env = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin", "ROS_MASTER_URI": "http://127.0.0.1:1",
           "ROS_IP": "127.0.0.1"}
    return subprocess.run(["bash", "-c", "source %s/setup.bash && %s" % (INSTALL, script)], capture_output=True,
                          text=True, timeout=timeout, env=env)


def test_the_install_space_lists_and_runs(tmp_path):
    built = subprocess.run([os.path.join(ROOT, "scripts", "build"), "install"], capture_output=True, text=True,
                           timeout=900, env=dict(os.environ, EMULATOR_BUILD_JOBS="2"))
    assert built.returncode == 0, built.stdout[-3000:] + built.stderr[-3000:]
    listed = clean_bash("rosrun emulator emulator --list-devices", 60)
    assert listed.returncode == 0, listed.stdout + listed.stderr
    origins = [line.strip()[len("from "):].split(" ")[0] for line in listed.stdout.splitlines()
               if line.strip().startswith("from ")]
    assert len(origins) >= 17, listed.stdout
    outside = [o for o in origins if not o.startswith(INSTALL + "/")]
    assert not outside, "found outside the install space: %s" % outside
    assert "failed to load" not in listed.stdout
    out = tmp_path / "out"
    ran = clean_bash("rosrun emulator emulator %s/share/emulator/models/example.yaml "
                     "--no-ros --mode free --duration 2 --out %s"
                     % (INSTALL, out), 120)
    assert ran.returncode == 0, ran.stderr
    events = [json.loads(line) for line in open(out / "events.jsonl")]
    assert events[-1]["event"] == "stop"
    assert not [e for e in events if e["event"] == "device_fault"]
    assert len([e for e in events if e["event"] == "configured"]) >= 2
    # motion control's compiled kinematics core and links are installed next to its Python package
    for module in ("_kinematics_core", "_link_core"):
        core = clean_bash("/usr/bin/python3 -c 'from motion_control import %s as m; print(m.__file__)'" % module, 60)
        assert core.returncode == 0, core.stderr
        assert core.stdout.strip().startswith(INSTALL + "/"), core.stdout
