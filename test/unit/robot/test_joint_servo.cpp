// One joint of the low-level controller: limits of position, speed and acceleration.
#include <gtest/gtest.h>

#include <cmath>

#include "joint_servo.hpp"

using emu::robot::JointServo;
using emu::robot::ServoLimits;

namespace {
ServoLimits limits() {
  ServoLimits l;
  l.lower = -3;
  l.upper = 3;
  l.velocity = 1.0;
  l.acceleration = 10.0;
  return l;
}
}  // namespace

TEST(JointServo, AStreamedFeasibleTargetIsFollowedWithoutLag) {
  JointServo s(limits(), 0);
  const double dt = 0.008, speed = 0.5;
  // ramp up within the acceleration limit, then cruise: the servo is exactly on target
  double v = 0, x = 0;
  for (int i = 0; i < 200; ++i) {
    v = std::min(speed, v + 5.0 * dt);
    x += v * dt;
    s.set_target(x);
    s.step(dt);
    EXPECT_NEAR(s.position(), x, 1e-12) << i;
  }
}

TEST(JointServo, AJumpIsTakenAtMostAtTheLimitsAndEndsExactlyOnTarget) {
  JointServo s(limits(), 0);
  s.set_target(1.0);
  double last_v = 0, peak = 0;
  for (int i = 0; i < 400; ++i) {
    s.step(0.01);
    EXPECT_LE(std::abs(s.velocity()), 1.0 + 1e-12);
    EXPECT_LE(std::abs(s.velocity() - last_v), 10.0 * 0.01 + 1e-9) << i;
    EXPECT_LE(s.position(), 1.0);  // no overshoot
    peak = std::max(peak, s.velocity());
    last_v = s.velocity();
  }
  EXPECT_EQ(s.position(), 1.0);
  EXPECT_EQ(s.velocity(), 0.0);
  EXPECT_NEAR(peak, 1.0, 1e-12);  // it did cruise at the speed limit
}

TEST(JointServo, TargetsBeyondThePositionLimitsAreClamped) {
  JointServo s(limits(), 0);
  EXPECT_FALSE(s.set_target(5.0));
  EXPECT_EQ(s.target(), 3.0);
  EXPECT_TRUE(s.set_target(2.0));
  for (int i = 0; i < 1000; ++i) s.step(0.01);
  EXPECT_EQ(s.position(), 2.0);
}

TEST(JointServo, HoldStopsWhereItStands) {
  JointServo s(limits(), 0);
  s.set_target(2.0);
  for (int i = 0; i < 50; ++i) s.step(0.01);
  const double here = s.position();
  s.hold();
  s.step(0.01);
  EXPECT_EQ(s.position(), here);
  EXPECT_EQ(s.velocity(), 0.0);
}

TEST(JointServo, ContinuousJointsHaveNoPositionLimit) {
  ServoLimits l = limits();
  l.limited = false;
  JointServo s(l, 0);
  EXPECT_TRUE(s.set_target(100.0));
}
