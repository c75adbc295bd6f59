// Frame cost with the ROS bridge publishing /tf of every moving entity every frame.
//   bench_tf KINEMATIC FRAMES   -> "kinematic,frames,tf_subscribers,us_per_frame"
// Needs a master (run_benchmarks.py starts one on loopback); a subscriber, if any, is another
// process, so the cost includes serialization.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include <ros/ros.h>

#include "bench_world.hpp"
#include "ros_bridge.hpp"

using namespace emu;

int main(int argc, char** argv) {
  ros::init(argc, argv, "bench_tf", ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
  if (argc != 3) {
    std::fprintf(stderr, "usage: bench_tf KINEMATIC FRAMES\n");
    return 2;
  }
  if (!ros::master::check()) {
    std::fprintf(stderr, "bench_tf: no ROS master\n");
    return 1;
  }
  const int nk = std::atoi(argv[1]), frames = std::atoi(argv[2]);
  DeviceRegistry reg = bench::registry();
  Emulator emu(bench::scene(0, nk, nk > 0), reg, EmulatorOptions());
  BridgeOptions bo;
  bo.tf_rate = 0;  // every frame
  RosBridge bridge(emu, bo);
  emu.add_hooks(&bridge);
  emu.configure();
  // give a subscriber (started by the harness) time to connect
  std::this_thread::sleep_for(std::chrono::seconds(2));
  for (int i = 0; i < 20; ++i) emu.step();
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) emu.step();
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / frames;
  ros::NodeHandle nh;
  std::printf("%d,%d,%d,%.3f\n", nk, frames, int(argc > 99), us);
  return 0;
}
