// The low-level controller: commands, the watchdog's protective stop, reset, bad targets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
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

TEST(LowLevelController, AGapInTheStreamIsCarriedOnAtItsPace) {
  // A motion controller's stream along a joint-space line, where a frame or two find no
  // command (it came late) and the next ones take two, as the robot's token bucket lets it. The
  // arm carries the stream on through the gap at its speed, so it is where the stream is at
  // every frame, on the line and on time; braking for the gap and catching up after it would
  // lag, and on a bending path cut its corner.
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 10.0);
  std::string why;
  const std::vector<double> d = {0.5, -0.2, 0.1, 0.05, 0.3, -0.4};  // rad/s: the stream's speed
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
    if (frame < 10) continue;  // from rest, the first cycles are a start
    const auto q = c.positions(), v = c.velocities(), on_time = along(frame + 1);
    for (size_t j = 0; j < 6; ++j) {
      EXPECT_NEAR(q[j], on_time[j], 1e-9) << "frame " << frame << (gap ? " (the gap)" : "") << ", joint " << j;
      EXPECT_NEAR(v[j], d[j], 1e-9) << "frame " << frame << (gap ? " (the gap)" : "") << ", joint " << j;
    }
  }
}

TEST(LowLevelController, AStreamThatStopsComingIsCarriedOnTwoCyclesAndThenBrakedOnItsWay) {
  // Carrying a late stream on is bounded: two cycles past its last command (what the robot keeps
  // for late commands). Then the stream has broken off, and the arm brakes on its way, as a
  // path-keeping stop does: it never turns back, and stops within its braking distance of where
  // the stream was carried to.
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 0.5);
  std::string why;
  const double period = 0.008, speed = 1.0, accel = 15.0;
  int k = 0;
  for (; k < 50; ++k) {
    ASSERT_NE(c.command({speed * k * period, 0, 0, 0, 0, 0}, why, period), LowLevelController::Verdict::Rejected);
    c.step(period);
  }
  const double last = speed * (k - 1) * period;
  double before = c.positions()[0];
  for (int f = 0; f < 40; ++f) {
    c.step(period);
    EXPECT_GE(c.positions()[0], before) << "frame " << f << ": it turned back";
    before = c.positions()[0];
  }
  EXPECT_EQ(c.mode(), Mode::Running);
  EXPECT_EQ(c.velocities()[0], 0);
  EXPECT_GT(c.positions()[0], last + speed * period);  // it was carried on, then braked
  EXPECT_LE(c.positions()[0], last + 3 * speed * period + speed * speed / (2 * accel) + 1e-9);
  // A stream that starts again from there is a new one: its first command, late, is not carried
  // on at a speed taken across the break (from where the old one was sent).
  const double from = c.positions()[0] + 0.001;
  ASSERT_NE(c.command({from, 0, 0, 0, 0, 0}, why, period), LowLevelController::Verdict::Rejected);
  c.step(period);
  c.step(period);  // its next command is late
  EXPECT_EQ(c.targets()[0], from);
  ASSERT_NE(c.command({from + 0.001, 0, 0, 0, 0, 0}, why, period), LowLevelController::Verdict::Rejected);
  c.step(period);
  c.step(period);  // late again, two cycles now: led on at the new stream's own speed, 0.125 rad/s
  EXPECT_NEAR(c.targets()[0], from + 0.003, 1e-12);
}

TEST(LowLevelController, AStreamThatStartsAgainWithABurstIsStillCarriedOnWhenLate) {
  // After a break the stream starts again with the late commands caught up in one frame (three,
  // as the robot allows). Its cycles count from there: a later late command is carried on as
  // before, not taken for a stream that runs ahead of the frames.
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 10.0);
  std::string why;
  const double period = 0.008, speed = 0.3;
  int k = 0;
  auto send = [&](int n) {
    for (; n > 0; --n)
      ASSERT_NE(c.command({speed * ++k * period, 0, 0, 0, 0, 0}, why, period), LowLevelController::Verdict::Rejected);
  };
  for (int f = 0; f < 30; ++f) send(1), c.step(period);
  for (int f = 0; f < 5; ++f) c.step(period);  // a break
  send(3);
  c.step(period);
  for (int f = 0; f < 5; ++f) send(1), c.step(period);
  const double last = speed * k * period;
  c.step(period);  // the next command is late
  EXPECT_NEAR(c.targets()[0], last + speed * period, 1e-12);
}

TEST(LowLevelController, AStreamThatEndsStandsOnItsLastTargetThroughLateFrames) {
  // A motion ends as a motion controller ends it: slowing down, then the last target sent every
  // cycle. Frames without a command (late ones) carry a slowing stream on to its stop at most,
  // never back, so the arm stands exactly on the last target.
  const ArmModel a = arm();
  LowLevelController c(a, 15.0, {}, 10.0);
  std::string why;
  const double period = 0.008;
  auto at = [&](int k) {  // 0.3 rad/s slowing to rest at k = 100, then standing
    const double s = std::min(k, 100) * period, T = 100 * period;
    return std::vector<double>{0.3 * (s - s * s / (2 * T)), 0, 0, 0, 0, 0};
  };
  int k = 0;
  std::vector<double> target = at(0);
  for (int frame = 0; frame < 200; ++frame) {
    const bool late = frame % 7 == 3;  // now and then a frame finds no command; the next takes two
    for (int n = late ? 0 : (frame % 7 == 4 ? 2 : 1); n > 0; --n)
      ASSERT_NE(c.command(at(++k), why, period), LowLevelController::Verdict::Rejected) << why;
    c.step(period);
    if (k > 100) {
      EXPECT_EQ(c.positions()[0], at(100)[0]) << "frame " << frame << (late ? " (late)" : "");
    }
  }
}

// A property over seeded random streams along curved joint paths (sums of sines from rest, within
// the joints' speed and the arm's acceleration), with random gaps: a frame or two without a command
// (it came late), after which the frames take two until the stream has caught up, as the robot's
// token bucket lets them. Wherever the gap falls, the arm stays on the path the stream traces: its
// joints never leave it to head each for its own target. A failure prints the seed.
TEST(LowLevelController, PropertyAGappyStreamStaysOnItsCurvedPath) {
  const ArmModel a = arm();
  const double period = 0.008;
  std::mt19937 rng(17);
  double worst_of_all = 0;
  for (int c = 0; c < 40; ++c) {
    const unsigned seed = rng();
    std::mt19937 r(seed);
    struct Wave {
      double amp, w, phase;
    };
    std::vector<std::vector<Wave>> waves(6);
    std::uniform_real_distribution<double> amp(0.05, 0.6), freq(0.2, 1.5), phase(0, 2 * M_PI);
    for (auto& jw : waves)
      for (int k = 0; k < 2; ++k) {
        Wave w{amp(r), 2 * M_PI * freq(r), phase(r)};
        // speed amp*w and acceleration amp*w^2 each within a quarter of the limits (3.14, 15)
        w.amp = std::min({w.amp, 0.75 / w.w, 3.5 / (w.w * w.w)});
        jw.push_back(w);
      }
    // from rest: each wave enters through a smooth ramp over the first second
    auto path = [&](double t) {
      std::vector<double> q(6, 0.0);
      const double ramp = t < 1 ? t * t * t * (10 - 15 * t + 6 * t * t) : 1;
      for (size_t j = 0; j < 6; ++j)
        for (const auto& w : waves[j]) q[j] += ramp * w.amp * (std::sin(w.w * t + w.phase) - std::sin(w.phase));
      return q;
    };
    // the path, densely sampled once; the distance in joint space from q to it near time t
    const double ds = 5e-4;
    std::vector<std::vector<double>> samples;
    for (int i = 0; i * ds <= 4.2; ++i) samples.push_back(path(i * ds));
    auto off_path = [&](const std::vector<double>& q, double t) {
      double best = 1e9;
      const int from = std::max(0, int((t - 0.05) / ds)), to = std::min(int(samples.size()) - 1, int((t + 0.05) / ds));
      for (int i = from; i < to; ++i) {
        const std::vector<double>&p0 = samples[i], &p1 = samples[i + 1];
        double dd = 0, dq = 0;
        for (size_t j = 0; j < 6; ++j) dd += (p1[j] - p0[j]) * (p1[j] - p0[j]), dq += (q[j] - p0[j]) * (p1[j] - p0[j]);
        const double u = dd > 0 ? std::clamp(dq / dd, 0.0, 1.0) : 0;
        double d2 = 0;
        for (size_t j = 0; j < 6; ++j) d2 += std::pow(q[j] - p0[j] - u * (p1[j] - p0[j]), 2);
        best = std::min(best, std::sqrt(d2));
      }
      return best;
    };
    LowLevelController ctl(a, 15.0, {}, 10.0);
    std::string why;
    // Command k is sent for cycle k and reaches the robot a frame or two late now and then (the
    // order kept). The robot takes them as its device does: a token per cycle, up to two kept for
    // late commands (three a frame at most), one command per token.
    std::uniform_real_distribution<double> chance(0, 1);
    const double late_share = std::uniform_real_distribution<double>(0.03, 0.15)(r);
    std::vector<int> arrival(600);
    for (size_t k = 1; k < arrival.size(); ++k) {
      const int delay = k > 10 && chance(r) < late_share ? 1 + int(r() % 2) : 0;
      arrival[k] = std::max(arrival[k - 1], int(k) + delay);
    }
    int taken = 0;
    double tokens = 0;
    for (int frame = 1; frame <= 500; ++frame) {
      tokens = std::min(tokens + 1, 1 + LowLevelController::kLeadCycles);
      const int before = taken;
      while (tokens >= 1 && arrival[taken + 1] <= frame) {
        tokens -= 1;
        ASSERT_NE(ctl.command(path(++taken * period), why, period), LowLevelController::Verdict::Rejected) << why;
      }
      ctl.step(period);
      const double off = off_path(ctl.positions(), taken * period);
      worst_of_all = std::max(worst_of_all, off);
      ASSERT_LT(off, 3e-4) << "seed " << seed << ", frame " << frame << (taken == before ? " (a gap)" : "") << ": "
                           << off << " rad off the path";
    }
  }
  std::cout << "worst distance from the path over all seeds: " << worst_of_all << " rad\n";
}
