"""Device types from a package of one's own, as a user adds them: examples/my_devices (one C++
and one Python device type) is built with catkin_make in an overlay workspace of its own, on top
of the emulator's, with nothing but find_package(catkin COMPONENTS emulator) and the emulator's
CMake functions; with the overlay sourced, the emulator lists both types and runs a scene with
both."""
import json
import os
import shutil
import subprocess

from conftest import ROOT

EXAMPLE = os.path.join(ROOT, "examples", "my_devices")
UNDERLAY = os.path.join(ROOT, "catkin_ws", "devel", "setup.bash")


def bash(script, cwd, timeout):
    # set -u off: ROS's setup scripts read unset variables
    return subprocess.run(["bash", "-c", script], cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:1", ROS_IP="127.0.0.1"))


def test_an_overlay_package_adds_a_cpp_and_a_python_device_type(tmp_path):
    ws = tmp_path / "my_ws"
    shutil.copytree(EXAMPLE, ws / "src" / "my_devices")
    built = bash("source %s && catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -j2" % UNDERLAY, str(ws), 600)
    assert built.returncode == 0, built.stdout[-3000:] + built.stderr[-3000:]
    overlay = "source %s && " % (ws / "devel" / "setup.bash")

    listed = bash(overlay + "rosrun emulator emulator --list-devices", str(ws), 60)
    assert listed.returncode == 0, listed.stderr
    assert "blinker  -  a lamp that blinks" in listed.stdout
    assert "tally  -  counts the entities within radius" in listed.stdout
    assert str(ws / "devel" / "lib" / "emulator_plugins" / "libblinker.so") in listed.stdout
    assert "failed to load" not in listed.stdout

    out = tmp_path / "out"
    ran = bash(overlay + "rosrun emulator emulator src/my_devices/scenes/lamp_and_tally.yaml --no-ros --mode free "
               "--duration 2 --out %s" % out, str(ws), 120)
    assert ran.returncode == 0, ran.stderr
    events = [json.loads(line) for line in open(out / "events.jsonl")]
    blinks = [e for e in events if e["device"] == "lamp" and e["event"] == "blink"]
    assert 7 <= len(blinks) <= 9, blinks  # every 0.25 s for 2 s
    tallies = [e["count"] for e in events if e["device"] == "tally" and e["event"] == "tally"]
    # the floor is counted from the start, the falling box once it comes within 0.5 m
    assert tallies[0] == 1 and 2 in tallies, tallies
    assert not [e for e in events if e["event"] == "device_fault"]
