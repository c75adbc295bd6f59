// Planning on a floor grid: around an obstacle through a gap, for omni and differential AGVs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planner.hpp"

using namespace agvnav;

namespace {
// 10 x 6 m with a wall across x = 5 except a 1.4 m gap at the top.
FloorGrid walled_floor() {
  FloorGrid g;
  g.origin_x = 0;
  g.origin_y = 0;
  g.resolution = 0.05;
  g.width = 200;
  g.height = 120;
  g.cells.assign(size_t(g.width) * g.height, 0);
  for (int y = 0; y < 92; ++y)
    for (int x = 96; x < 104; ++x) g.cells[size_t(y) * g.width + x] = 100;
  g.prepare();
  return g;
}
}  // namespace

TEST(Planning, FootprintAgainstTheGrid) {
  FloorGrid g = walled_floor();
  EXPECT_TRUE(g.footprint_free(2, 2, 0, 0.9, 0.6, 0.05));
  EXPECT_FALSE(g.footprint_free(4.4, 2, 0, 0.9, 0.6, 0.05));        // its front is in the wall (x 4.8)
  EXPECT_TRUE(g.footprint_free(4.4, 2, M_PI / 2, 0.9, 0.6, 0.05));  // turned, it fits
  EXPECT_FALSE(g.footprint_free(0.2, 2, 0, 0.9, 0.6, 0.05));        // off the map
}

TEST(Planning, AroundTheWallThroughTheGap) {
  for (bool differential : {false, true}) {
    FloorGrid g = walled_floor();
    PlanRequest r;
    r.start = {2, 1.5, 0};
    r.goal = {8, 1.5, 0};
    r.differential = differential;
    r.time_limit = 2.0;
    PlanResult p = plan(g, r);
    ASSERT_TRUE(p.ok) << p.message;
    ASSERT_GT(p.poses.size(), 10u);
    EXPECT_NEAR(p.poses.front().x, 2, 1e-6);
    EXPECT_NEAR(p.poses.back().x, 8, 1e-6);
    EXPECT_NEAR(p.poses.back().y, 1.5, 1e-6);
    bool through_gap = false;
    for (const auto& q : p.poses) {
      ASSERT_TRUE(g.footprint_free(q.x, q.y, q.yaw, r.length, r.width, 0.0)) << q.x << " " << q.y;
      through_gap |= std::abs(q.x - 5) < 0.2 && q.y > 4.6;
    }
    EXPECT_TRUE(through_gap);
    EXPECT_GT(p.length, 6.0);  // the detour is longer than the straight line
  }
}

TEST(Planning, TheDistanceTransformAgreesWithTheFullCheck) {
  FloorGrid g = walled_floor();
  FloorGrid raw = g;
  raw.clearance.clear();  // the cell-by-cell check only
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(0, 10), uy(0, 6), uyaw(-M_PI, M_PI);
  for (int i = 0; i < 5000; ++i) {
    const double x = ux(rng), y = uy(rng), yaw = uyaw(rng);
    ASSERT_EQ(g.footprint_free(x, y, yaw, 0.9, 0.6, 0.05), raw.footprint_free(x, y, yaw, 0.9, 0.6, 0.05))
        << x << " " << y;
  }
}

TEST(Planning, ImpossibleRequestsSayWhy) {
  FloorGrid g = walled_floor();
  PlanRequest r;
  r.start = {5, 2, 0};  // in the wall
  r.goal = {8, 2, 0};
  PlanResult p = plan(g, r);
  EXPECT_FALSE(p.ok);
  EXPECT_EQ(p.message, "the start pose is in collision (or off the map)");
}

TEST(Planning, AroundAMarkedRectangle) {
  // a parked AGV turned 30 degrees in the open half of the floor: the plan keeps clear of it
  FloorGrid g = walled_floor();
  g.mark_rectangle(3, 1.5, M_PI / 6, 0.9, 0.6);
  g.prepare();
  EXPECT_TRUE(g.occupied(3, 1.5));
  EXPECT_TRUE(g.occupied(3 + 0.44 * std::cos(M_PI / 6), 1.5 + 0.44 * std::sin(M_PI / 6)));  // its front corner side
  EXPECT_FALSE(g.occupied(3 + 0.6 * std::cos(M_PI / 6), 1.5 + 0.6 * std::sin(M_PI / 6)));
  EXPECT_FALSE(g.occupied(3, 2.0));  // 0.5 m beside its axis: past its half width and a cell
  PlanRequest r;
  r.start = {1.2, 1.5, 0};
  r.goal = {4.2, 1.5, 0};
  PlanResult p = plan(g, r);
  ASSERT_TRUE(p.ok) << p.message;
  double nearest = 1e9;
  for (const auto& q : p.poses) {
    ASSERT_TRUE(g.footprint_free(q.x, q.y, q.yaw, r.length, r.width, 0.0)) << q.x << " " << q.y;
    nearest = std::min(nearest, std::hypot(q.x - 3, q.y - 1.5));
  }
  EXPECT_GT(nearest, 0.6);  // it went round, not through
}

TEST(Planning, RectanglesOverlap) {
  const Rect agv{0, 0, 0, 0.9, 0.6};
  EXPECT_TRUE(overlap(agv, Rect{0.6, 0, 0, 0.4, 0.4}));
  EXPECT_FALSE(overlap(agv, Rect{0.7, 0, 0, 0.4, 0.4}));                             // 0.05 m in front of it
  EXPECT_FALSE(overlap(agv, Rect{0, 0.55, 0, 0.4, 0.4}));                            // beside it
  EXPECT_TRUE(overlap(Rect{0, 0, M_PI / 2, 0.9, 0.6}, Rect{0, 0.55, 0, 0.4, 0.4}));  // turned, it reaches
  // corner to corner: apart along the diagonal although the bounding boxes overlap
  EXPECT_FALSE(overlap(Rect{0, 0, M_PI / 4, 1, 1}, Rect{0.9, 0.9, 0, 0.5, 0.5}));
  EXPECT_TRUE(overlap(Rect{0, 0, M_PI / 4, 1, 1}, Rect{0.5, 0.5, 0, 0.5, 0.5}));
}
