// The AGV's velocity controller: limits, ramps, the command watchdog, bad commands, motion.
#include <gtest/gtest.h>

#include <cmath>

#include "drive.hpp"

using namespace agv;

namespace {
DriveLimits limits(bool differential = false) {
  DriveLimits l;
  l.max_speed = {1.0, 0.5, 1.0};
  l.max_accel = {0.5, 0.5, 1.0};
  l.cmd_timeout = 0.5;
  l.differential = differential;
  return l;
}
}  // namespace

TEST(Drive, RampsToTheTargetWithinTheAccelerationLimit) {
  Drive d(limits());
  bool clamped;
  ASSERT_EQ(d.command({0.8, 0, 0}, 0.0, clamped), "");
  EXPECT_FALSE(clamped);
  double x = 0, y = 0, yaw = 0;
  for (int i = 1; i <= 100; ++i) {
    d.command({0.8, 0, 0}, i * 0.01, clamped);
    d.step(i * 0.01, 0.01, x, y, yaw);
    EXPECT_LE(d.velocity().vx, 0.5 * i * 0.01 + 1e-12);  // never faster than the ramp allows
  }
  EXPECT_NEAR(d.velocity().vx, 0.5, 1e-9);  // 1 s at 0.5 m/s^2
  EXPECT_NEAR(x, 0.5 * 0.5 * 1.0 * 1.0, 0.005);
  for (int i = 101; i <= 200; ++i) {
    d.command({0.8, 0, 0}, i * 0.01, clamped);
    d.step(i * 0.01, 0.01, x, y, yaw);
  }
  EXPECT_NEAR(d.velocity().vx, 0.8, 1e-9);
}

TEST(Drive, ClampsToTheLimitsAndSaysSo) {
  Drive d(limits());
  bool clamped;
  d.command({3.0, -2.0, 0.1}, 0, clamped);
  EXPECT_TRUE(clamped);
  EXPECT_DOUBLE_EQ(d.target().vx, 1.0);
  EXPECT_DOUBLE_EQ(d.target().vy, -0.5);
  EXPECT_DOUBLE_EQ(d.target().wz, 0.1);
}

TEST(Drive, DifferentialIgnoresVy) {
  Drive d(limits(true));
  bool clamped;
  d.command({0.2, 0.4, 0}, 0, clamped);
  EXPECT_DOUBLE_EQ(d.target().vy, 0.0);
}

TEST(Drive, TheWatchdogStopsIt) {
  Drive d(limits());
  bool clamped;
  double x = 0, y = 0, yaw = 0;
  d.command({0.5, 0, 0}, 0, clamped);
  for (int i = 1; i <= 40; ++i) d.step(i * 0.01, 0.01, x, y, yaw);  // 0.4 s: still commanded
  EXPECT_FALSE(d.timed_out());
  EXPECT_DOUBLE_EQ(d.target().vx, 0.5);
  for (int i = 41; i <= 60; ++i) d.step(i * 0.01, 0.01, x, y, yaw);
  EXPECT_TRUE(d.timed_out());
  EXPECT_DOUBLE_EQ(d.target().vx, 0.0);
  for (int i = 61; i <= 200; ++i) d.step(i * 0.01, 0.01, x, y, yaw);
  EXPECT_DOUBLE_EQ(d.velocity().vx, 0.0);  // it ramped down and stands
}

TEST(Drive, NanOrInfiniteCommandsAreRejectedAndItStops) {
  Drive d(limits());
  bool clamped;
  d.command({0.5, 0, 0}, 0, clamped);
  EXPECT_NE(d.command({NAN, 0, 0}, 0.1, clamped), "");
  EXPECT_DOUBLE_EQ(d.target().vx, 0.0);
  EXPECT_NE(d.command({0, 0, INFINITY}, 0.2, clamped), "");
  EXPECT_DOUBLE_EQ(d.target().wz, 0.0);
}

TEST(Drive, ConstantTwistFollowsTheArcExactly) {
  DriveLimits l = limits();
  l.max_accel = {1e9, 1e9, 1e9};  // no ramp, to compare with the circle
  Drive d(l);
  bool clamped;
  double x = 0, y = 0, yaw = 0;
  const double v = 0.5, w = 0.25;  // radius 2 m
  const int n = int(std::round(2 * M_PI / w / 0.01));
  for (int i = 1; i <= n; ++i) {
    d.command({v, 0, w}, i * 0.01, clamped);
    d.step(i * 0.01, 0.01, x, y, yaw);
    // on the circle of radius 2 centred at (0, 2)
    ASSERT_NEAR(std::hypot(x, y - 2.0), 2.0, 1e-6);
  }
  EXPECT_NEAR(std::hypot(x, y), 0, 0.01);  // back where it started
}
