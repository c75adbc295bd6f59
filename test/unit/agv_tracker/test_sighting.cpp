// What the tracker's camera sees and reports, against geometry: its view's edges, the
// calibration error turning about its nadir, seeded noise and dropouts of their size, latency.
#include <gtest/gtest.h>

#include <cmath>

#include "sighting.hpp"

using namespace agv_tracker;
using emu::Pose;
using emu::Quat;
using emu::Vec3;

namespace {
Camera ceiling(double height) {
  Camera c;
  c.pose = Pose(Vec3(1, 2, height), Quat::Identity());  // looking down its -z: at the floor
  c.fov_x = 2 * std::atan(0.5);                         // 1 m either side at 2 m below it
  c.fov_y = 2 * std::atan(0.25);
  c.range = 10;
  return c;
}
}  // namespace

TEST(Sighting, TheViewEndsWhereItsAnglesSay) {
  const Camera c = ceiling(2.3);  // a marker 0.3 m high is 2 m below it
  EXPECT_TRUE(c.sees(Vec3(1, 2, 0.3)));
  EXPECT_TRUE(c.sees(Vec3(1.999, 2, 0.3)));
  EXPECT_FALSE(c.sees(Vec3(2.001, 2, 0.3)));
  EXPECT_TRUE(c.sees(Vec3(1, 2.499, 0.3)));
  EXPECT_FALSE(c.sees(Vec3(1, 2.501, 0.3)));
  EXPECT_FALSE(c.sees(Vec3(1, 2, 2.4)));  // above it
  Camera near = c;
  near.range = 1.5;
  EXPECT_FALSE(near.sees(Vec3(1, 2, 0.3)));  // beyond its range
  // tilted: turned 90 degrees about x, it looks along the world's +y
  Camera side = c;
  side.pose.q = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()));
  EXPECT_TRUE(side.sees(Vec3(1, 5, 2.3)));
  EXPECT_FALSE(side.sees(Vec3(1, 2, 0.3)));
}

TEST(Sighting, ACalibrationErrorTurnsThePictureAboutTheNadir) {
  const Vec3 nadir(1, 2, 0);
  const Calibration none, shift{0.1, -0.2, 0}, turn{0, 0, M_PI / 2};
  const Pose2 p{3, 2, 0.5};
  const Pose2 a = none.apply(p, nadir), b = shift.apply(p, nadir), c = turn.apply(p, nadir);
  EXPECT_DOUBLE_EQ(a.x, 3);
  EXPECT_DOUBLE_EQ(b.x, 3.1);
  EXPECT_DOUBLE_EQ(b.y, 1.8);
  EXPECT_NEAR(c.x, 1, 1e-12);  // 2 m east of the nadir turned a quarter: 2 m north
  EXPECT_NEAR(c.y, 4, 1e-12);
  EXPECT_NEAR(c.yaw, 0.5 + M_PI / 2, 1e-12);
  EXPECT_NEAR(turn.apply(Pose2{1, 2, 0}, nadir).x, 1, 1e-12);  // the nadir stays where it is
  EXPECT_NEAR(turn.apply(Pose2{1, 2, 0}, nadir).y, 2, 1e-12);
}

TEST(Sighting, NoiseAndDropoutsHaveTheirSizeAndRepeatWithTheSeed) {
  std::vector<Sighting> truth;
  for (int i = 0; i < 4000; ++i) truth.push_back({"agv_" + std::to_string(i), {0.5, -0.5, 0.2}});
  const Noise noise{0.02, 0.01, 0.25};
  std::mt19937_64 rng(7), again(7);
  const auto seen = report(truth, {}, Vec3::Zero(), noise, rng);
  EXPECT_NEAR(double(seen.size()) / truth.size(), 0.75, 0.03);
  double sx = 0, sxx = 0, syaw = 0;
  for (const auto& s : seen) {
    sx += s.pose.x - 0.5;
    sxx += (s.pose.x - 0.5) * (s.pose.x - 0.5);
    syaw += (s.pose.yaw - 0.2) * (s.pose.yaw - 0.2);
  }
  EXPECT_NEAR(sx / seen.size(), 0, 0.002);
  EXPECT_NEAR(std::sqrt(sxx / seen.size()), 0.02, 0.002);
  EXPECT_NEAR(std::sqrt(syaw / seen.size()), 0.01, 0.001);
  const auto repeat = report(truth, {}, Vec3::Zero(), noise, again);
  ASSERT_EQ(repeat.size(), seen.size());
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(repeat[i].pose.x, seen[i].pose.x);
}

TEST(Sighting, PicturesGoOutTheirLatencyLaterInOrder) {
  Outbox box;
  for (int k = 0; k < 5; ++k) box.add({0.1 * k, 0.1 * k + 0.25, {}});
  EXPECT_TRUE(box.out(0.2).empty());
  auto first = box.out(0.35);  // taken at 0 and 0.1
  ASSERT_EQ(first.size(), 2u);
  EXPECT_DOUBLE_EQ(first[0].taken, 0);
  EXPECT_DOUBLE_EQ(first[1].taken, 0.1);
  EXPECT_EQ(box.out(1.0).size(), 3u);
  EXPECT_TRUE(box.out(2.0).empty());
}
