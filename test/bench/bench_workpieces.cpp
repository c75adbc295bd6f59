// Workpiece frame cost without ROS (run by bench_workpieces.py):
//   bench_workpieces frozen N FRAMES          N frozen workpieces, 20 kept moving
//   bench_workpieces resting N FREEZE AUTODISABLE FRAMES
//                                             N workpieces dropped on a floor, then measured at
//                                             rest: frozen by the pool (FREEZE 1) or all kept
//                                             dynamic (FREEZE 0), with ODE's sleeping on or off
// Prints "n,us_per_frame,dynamic,frozen".
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "emulator/emulator.hpp"

using namespace emu;

namespace {

WorkpieceType plate() {
  WorkpieceType t;
  t.name = "plate";
  t.body.push_back(Shape::box(Vec3(0.08, 0.06, 0.01)));
  t.mass = 0.05;
  t.pool = 32;
  return t;
}

Scene floor_scene(bool auto_disable, bool freeze) {
  Scene s;
  s.settings.physics.auto_disable = auto_disable;
  s.settings.physics.physics_dt = 1.0 / (s.settings.frame_rate * s.settings.substeps);
  s.settings.workpieces.freeze = freeze;
  s.settings.workpieces.max_bodies = 20000;
  EntitySpec f;
  f.name = "floor";
  f.pose = Pose(Vec3(0, 0, -0.05), Quat::Identity());
  f.shapes.push_back(Shape::box(Vec3(400, 400, 0.1)));
  s.entities.push_back(f);
  s.entity_where.push_back({"bench", 0});
  s.workpiece_types.push_back(plate());
  s.workpiece_where.push_back({"bench", 0});
  return s;
}

Pose grid(int i, double z) { return Pose(Vec3((i % 100) * 0.15 - 7.5, (i / 100) * 0.15 - 7.5, z), Quat::Identity()); }

double time_frames(Emulator& emu, int frames, const std::function<void()>& between = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    emu.step();
    if (between) between();
  }
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / frames;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  DeviceRegistry reg;
  if (mode == "frozen" && argc == 4) {
    const int n = std::atoi(argv[2]), frames = std::atoi(argv[3]);
    Emulator emu(floor_scene(true, true), reg, EmulatorOptions());
    emu.configure();
    auto& wp = emu.workpieces();
    // created touching the floor: released in collision, frozen at once
    for (int i = 0; i < n; ++i) wp.create("plate", grid(i, 0.004), "bench");
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    // the bench's own 20: a frozen one is recycled into a new one falling (not a scan of all)
    std::vector<std::uint32_t> moving;
    auto keep_20_moving = [&] {
      for (auto& id : moving) {
        if (wp.get(id)->state != WorkpieceManager::State::Frozen) continue;
        wp.destroy(id, "recycled");
        id = wp.create("plate", Pose(Vec3(100 + u(rng), u(rng), 0.5 + 0.3 * u(rng)), Quat::Identity()), "bench");
      }
      while (moving.size() < 20)
        moving.push_back(
            wp.create("plate", Pose(Vec3(100 + u(rng), u(rng), 0.5 + 0.3 * u(rng)), Quat::Identity()), "bench"));
    };
    keep_20_moving();
    for (int i = 0; i < 50; ++i) {
      emu.step();
      keep_20_moving();
    }
    const double us = time_frames(emu, frames, keep_20_moving);
    std::printf("%d,%.3f,%zu,%zu\n", n, us, wp.count(WorkpieceManager::State::Dynamic),
                wp.count(WorkpieceManager::State::Frozen));
    return 0;
  }
  if (mode == "resting" && argc == 6) {
    const int n = std::atoi(argv[2]), frames = std::atoi(argv[5]);
    const bool freeze = std::atoi(argv[3]) != 0, sleep = std::atoi(argv[4]) != 0;
    Emulator emu(floor_scene(sleep, freeze), reg, EmulatorOptions());
    emu.configure();
    auto& wp = emu.workpieces();
    for (int i = 0; i < n; ++i) wp.create("plate", grid(i, 0.05), "bench");  // 4.5 cm drop
    for (int i = 0; i < 300; ++i) emu.step();                                // 3 s: all at rest
    const double us = time_frames(emu, frames);
    std::printf("%d,%.3f,%zu,%zu\n", n, us, wp.count(WorkpieceManager::State::Dynamic),
                wp.count(WorkpieceManager::State::Frozen));
    return 0;
  }
  std::fprintf(stderr, "usage: bench_workpieces frozen N FRAMES | resting N FREEZE AUTODISABLE FRAMES\n");
  return 2;
}
