// Planner benchmark: a 50 x 30 m factory floor at 5 cm with 200 random rectangular obstacles;
// random start/goal pairs in free space; prints one line per plan: "ok,ms,length".
//   bench_planner [PLANS] [SEED] [differential 0|1]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "planner.hpp"

using namespace agvnav;

int main(int argc, char** argv) {
  const int plans = argc > 1 ? std::atoi(argv[1]) : 100;
  const unsigned seed = argc > 2 ? unsigned(std::atoi(argv[2])) : 1;
  const bool diff = argc > 3 && std::atoi(argv[3]) != 0;
  std::mt19937 rng(seed);
  FloorGrid g;
  g.resolution = 0.05;
  g.width = 1000;
  g.height = 600;
  g.cells.assign(size_t(g.width) * g.height, 0);
  std::uniform_real_distribution<double> ux(1, 49), uy(1, 29), us(0.3, 2.0);
  for (int k = 0; k < 200; ++k) {  // machines, racks, pillars
    const double cx = ux(rng), cy = uy(rng), sx = us(rng), sy = us(rng);
    for (int y = std::max(0, int((cy - sy / 2) / 0.05)); y < std::min(g.height, int((cy + sy / 2) / 0.05)); ++y)
      for (int x = std::max(0, int((cx - sx / 2) / 0.05)); x < std::min(g.width, int((cx + sx / 2) / 0.05)); ++x)
        g.cells[size_t(y) * g.width + x] = 100;
  }
  g.prepare();
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  auto free_pose = [&] {
    for (;;) {
      Pose2 p{ux(rng), uy(rng), yaw(rng)};
      if (g.footprint_free(p.x, p.y, p.yaw, 0.9, 0.6, 0.05)) return p;
    }
  };
  for (int i = 0; i < plans; ++i) {
    PlanRequest r;
    r.start = free_pose();
    r.goal = free_pose();
    r.differential = diff;
    r.time_limit = 2.0;
    const auto t0 = std::chrono::steady_clock::now();
    PlanResult p = plan(g, r);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%d,%.3f,%.3f\n", p.ok ? 1 : 0, ms, p.length);
    std::fflush(stdout);
  }
  return 0;
}
