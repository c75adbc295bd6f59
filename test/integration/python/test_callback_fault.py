"""Issue 14, item 7: a C++ device whose ROS subscriber callback throws is faulted alone, as a
throwing hook is, and the emulator runs on. A small plugin is compiled here (its callback throws
on a message it cannot take), loaded through EMULATOR_PLUGIN_PATH, and sent that message with a
real master and rostopic."""
import json
import os
import shutil
import subprocess
import time

import pytest

from conftest import EMULATOR_BIN, ROOT, free_port

PLUGIN = r'''
#include <std_msgs/Float64.h>
#include <ros/ros.h>
#include <stdexcept>
#include "emulator/device.hpp"
#include "emulator/ros.hpp"

namespace {
class Touchy final : public emu::Device {
 public:
  void configure(emu::DeviceContext& ctx) override {
    if (ros::NodeHandle* nh = emu::ros_node(ctx))
      sub_ = nh->subscribe<std_msgs::Float64>("poke", 10, [this](const std_msgs::Float64::ConstPtr& m) {
        ++pokes_;
        if (m->data < 0) throw std::runtime_error("cannot take a negative poke");
      });
  }
  ros::Subscriber sub_;
  int pokes_ = 0;
};
}  // namespace

EMULATOR_REGISTER_DEVICES(reg) {
  auto t = emu::DeviceType::of<Touchy>("touchy");
  t.doc = "throws in its ROS callback on a negative poke";
  reg.add(std::move(t));
}
'''


@pytest.fixture(scope="module")
def plugin_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("touchy")
    (d / "touchy.cpp").write_text(PLUGIN)
    include = os.path.join(ROOT, "catkin_ws", "src", "emulator", "include")
    r = subprocess.run(["g++", "-std=c++17", "-shared", "-fPIC", "-O0", "-I", include, "-I", include + "_ros",
                        "-I", "/usr/include/eigen3",
                        str(d / "touchy.cpp"), "-o", str(d / "libtouchy.so")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return str(d)


def test_a_throwing_cpp_callback_faults_its_device_alone(tmp_path, plugin_dir):
    port = free_port()
    env = dict(os.environ)
    env.update({"ROS_MASTER_URI": "http://127.0.0.1:%d" % port, "ROS_IP": "127.0.0.1", "ROS_HOSTNAME": "127.0.0.1",
                "ROS_HOME": str(tmp_path), "EMULATOR_PLUGIN_PATH": plugin_dir})
    scene = tmp_path / "touchy.yaml"
    scene.write_text("devices:\n  - {type: touchy, name: touchy}\n  - {type: presence_sensor, name: other}\n")
    out = tmp_path / "out"
    emu = subprocess.Popen([EMULATOR_BIN, str(scene), "--start-master", "--mode", "realtime", "--duration", "8",
                            "--out", str(out)], env=env, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 30
        while time.time() < deadline and not (out / "perf.csv").exists():
            time.sleep(0.1)
        time.sleep(1.0)
        pub = subprocess.run([shutil.which("rostopic") or "rostopic", "pub", "-1", "/touchy/poke", "std_msgs/Float64",
                              "--", "-1.0"], env=env, capture_output=True, text=True, timeout=60)
        assert pub.returncode == 0, pub.stderr
        _, err = emu.communicate(timeout=60)
    finally:
        if emu.poll() is None:
            emu.kill()
    assert emu.returncode == 0, err
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    faults = [e for e in events if e["event"] == "device_fault"]
    assert [(e["device"], e["hook"]) for e in faults] == [("touchy", "ros_callback")], faults
    assert "cannot take a negative poke" in faults[0]["error"]
    stop = events[-1]
    assert stop["event"] == "stop" and stop["frames"] >= 700  # it ran its 8 s to the end
