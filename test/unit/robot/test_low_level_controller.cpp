// The low-level controller: commands, the watchdog's protective stop, reset, bad targets.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "low_level_controller.hpp"

using namespace emu::robot;

namespace {
ArmModel arm() {
  const std::string p = EMULATOR_MODELS_DIR "/robots/arm5_finger_gripper.urdf";
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return ArmModel::from_urdf(s.str(), p);
}
}  // namespace

TEST(LowLevelController, FollowsCommandsAndTheWatchdogStopsItWhenTheyCease) {
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 0.05);
  std::string why;
  EXPECT_EQ(c.mode(), Mode::Idle);
  for (int i = 0; i < 10; ++i) c.step(0.01);  // idle: no watchdog before the first command
  EXPECT_EQ(c.mode(), Mode::Idle);
  std::vector<double> t(6, 0.0);
  for (int i = 0; i < 50; ++i) {
    t[0] += 0.005;
    ASSERT_EQ(c.command(t, why), LowLevelController::Verdict::Accepted) << why;
    EXPECT_FALSE(c.step(0.01));
  }
  EXPECT_EQ(c.mode(), Mode::Running);
  EXPECT_NEAR(c.positions()[0], 0.25, 1e-12);
  // no more commands: 5 frames are within the timeout, the 6th is not
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(c.step(0.01)) << i;
  EXPECT_TRUE(c.step(0.01));
  EXPECT_EQ(c.mode(), Mode::ProtectiveStop);
  const double held = c.positions()[0];
  t[0] = 1.0;
  EXPECT_EQ(c.command(t, why), LowLevelController::Verdict::Rejected);
  EXPECT_NE(why.find("reset"), std::string::npos);
  c.step(0.01);
  EXPECT_EQ(c.positions()[0], held);
  ASSERT_TRUE(c.reset(why));
  EXPECT_EQ(c.mode(), Mode::Idle);
  EXPECT_EQ(c.command(t, why), LowLevelController::Verdict::Accepted);
  c.step(0.01);
  EXPECT_GT(c.positions()[0], held);  // moves again
}

TEST(LowLevelController, BadTargetsAreRejectedWholeAndLimitsClamped) {
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 0.05);
  std::string why;
  std::vector<double> t(6, 0.1);
  t[3] = std::nan("");
  EXPECT_EQ(c.command(t, why), LowLevelController::Verdict::Rejected);
  EXPECT_NE(why.find("wrist_1"), std::string::npos);
  EXPECT_EQ(c.command(std::vector<double>(5, 0.0), why), LowLevelController::Verdict::Rejected);
  c.step(0.01);
  for (double q : c.positions()) EXPECT_EQ(q, 0.0);  // nothing of the bad command was applied
  t[3] = 0;
  t[2] = 4.0;  // the elbow's limit is pi
  EXPECT_EQ(c.command(t, why), LowLevelController::Verdict::Clamped);
  EXPECT_NE(why.find("elbow"), std::string::npos);
  c.step(0.01);
  EXPECT_TRUE(c.clamped_this_step());
  EXPECT_FALSE(c.reset(why));  // not in a protective stop
}

// Issue 14, item 6: a huge but finite target is clamped (as the README says), not dropped, and
// nothing overflows.
TEST(LowLevelController, HugeTargetsAreClampedNotDropped) {
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 0.05);
  std::string why;
  for (double huge : {1e308, -1e308, 1e20}) {
    for (int i = 0; i < 20; ++i) {  // streamed, so that the watchdog does not stop it
      ASSERT_EQ(c.command(std::vector<double>(6, huge), why), LowLevelController::Verdict::Clamped)
          << huge << ": " << why;
      c.step(0.01);
    }
    for (double q : c.positions()) EXPECT_TRUE(std::isfinite(q) && std::abs(q) <= JointServo::kUnlimitedBound) << q;
  }
}

TEST(LowLevelController, InitialPositionsOutsideTheLimitsAreAnError) {
  const ArmModel a = arm();
  EXPECT_THROW(LowLevelController(a, 15.0, {0, 0, 4.0, 0, 0, 0}, 0.05), std::invalid_argument);
  EXPECT_THROW(LowLevelController(a, 15.0, {0, 0}, 0.05), std::invalid_argument);
}

TEST(LowLevelController, AJumpIsTakenWithAllJointsInStep) {
  // A target far beyond one frame's reach: the joints move together, so at every step each
  // has covered the same fraction of its way (the arm stays on the joint-space line).
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 10.0);
  std::string why;
  const std::vector<double> goal = {0.5, -0.2, 0.1, 0.05, 0.3, -0.4};
  ASSERT_NE(c.command(goal, why), LowLevelController::Verdict::Rejected);
  for (int i = 0; i < 300; ++i) {
    c.step(0.008);
    const auto q = c.positions();
    const double f = q[0] / goal[0];
    for (size_t j = 1; j < 6; ++j) EXPECT_NEAR(q[j] / goal[j], f, 1e-9) << "step " << i << " joint " << j;
    for (double v : c.velocities()) EXPECT_LE(std::abs(v), M_PI + 1e-9);
  }
  for (size_t j = 0; j < 6; ++j) EXPECT_NEAR(c.positions()[j], goal[j], 1e-12);
}

TEST(LowLevelController, AGapInTheStreamIsBrakedOnThePath) {
  // A motion controller's stream along a joint-space line, where a frame or two find no
  // command (it came late) and the next ones take two, as the robot's token bucket lets it. The arm
  // brakes in the gap with all joints in step, as a path-keeping stop does, so it stays on
  // the line and the tool on its path; each joint braking alone would take it off.
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 10.0);
  std::string why;
  const std::vector<double> d = {0.5, -0.2, 0.1, 0.05, 0.3, -0.4};  // rad/s: the stream's speed
  double norm2 = 0;
  for (double x : d) norm2 += x * x;
  const double period = 0.008;
  auto along = [&](int k) {
    std::vector<double> t(6);
    for (size_t j = 0; j < 6; ++j) t[j] = d[j] * k * period;
    return t;
  };
  // commands per frame: a one-frame gap, then a two-frame gap
  std::vector<int> burst(20, 1);
  for (int n : {0, 2, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 2, 2, 1, 1, 1, 1, 1, 1}) burst.push_back(n);
  int sent = 0;
  for (int frame = 0; frame < 200; ++frame) {
    const bool gap = burst[frame % burst.size()] == 0;
    for (int n = burst[frame % burst.size()]; n > 0; --n)
      ASSERT_NE(c.command(along(++sent), why, period), LowLevelController::Verdict::Rejected) << why;
    c.step(period);
    const auto q = c.positions();
    double s = 0, off = 0;
    for (size_t j = 0; j < 6; ++j) s += q[j] * d[j] / norm2;
    for (size_t j = 0; j < 6; ++j) off += (q[j] - s * d[j]) * (q[j] - s * d[j]);
    EXPECT_LT(std::sqrt(off), 1e-9) << "frame " << frame << (gap ? " (the gap)" : "");
  }
}
