// Core frame cost without ROS:
//   bench_core frame STATIC KINEMATIC FRAMES   -> "static,kinematic,frames,us_per_frame"
//   bench_core jitter RATE_HZ SECONDS          -> "rate,frames,p50_us,p99_us,max_us,overruns"
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench_world.hpp"
#include "emulator/pacer.hpp"

using namespace emu;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_core frame STATIC KINEMATIC FRAMES | jitter RATE SECONDS\n");
    return 2;
  }
  const std::string mode = argv[1];
  DeviceRegistry reg = bench::registry();
  if (mode == "frame" && argc == 5) {
    const int ns = std::atoi(argv[2]), nk = std::atoi(argv[3]), frames = std::atoi(argv[4]);
    Emulator emu(bench::scene(ns, nk, nk > 0), reg, EmulatorOptions());
    emu.configure();
    for (int i = 0; i < 20; ++i) emu.step();  // warm caches and the hash space
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < frames; ++i) emu.step();
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / frames;
    std::printf("%d,%d,%d,%.3f\n", ns, nk, frames, us);
    return 0;
  }
  if (mode == "jitter" && argc == 4) {
    const double rate = std::atof(argv[2]), seconds = std::atof(argv[3]);
    Scene s = bench::scene(0, 0, false);
    s.settings.frame_rate = rate;
    s.settings.physics.physics_dt = 1.0 / (rate * s.settings.substeps);
    Emulator emu(s, reg, EmulatorOptions());
    emu.configure();
    Pacer pacer(emu, PaceMode::Realtime);
    pacer.run(seconds);
    std::vector<float> e = pacer.start_errors_us();
    std::sort(e.begin(), e.end());
    auto pct = [&](double q) {
      return e.empty() ? 0.0 : double(e[std::min(e.size() - 1, size_t(q * (e.size() - 1)))]);
    };
    std::printf("%.1f,%zu,%.1f,%.1f,%.1f,%llu\n", rate, e.size(), pct(0.5), pct(0.99),
                e.empty() ? 0.0 : double(e.back()), static_cast<unsigned long long>(emu.stats().overruns));
    return 0;
  }
  std::fprintf(stderr, "bad arguments\n");
  return 2;
}
