#include <gtest/gtest.h>

#include "emulator/pose.hpp"

using namespace emu;

TEST(Pose, ComposeAndInverse) {
  Pose a = Pose::from_xyz_rpy(Vec3(1, 2, 3), Vec3(0.1, -0.2, 0.3));
  Pose b = Pose::from_xyz_rpy(Vec3(-0.5, 0, 2), Vec3(0, 0.4, -1.0));
  Pose id = a * a.inverse();
  EXPECT_NEAR(id.p.norm(), 0, 1e-12);
  EXPECT_NEAR(id.q.angularDistance(Quat::Identity()), 0, 1e-9);
  Vec3 v(0.3, -0.7, 1.1);
  EXPECT_NEAR(((a * b) * v - a * (b * v)).norm(), 0, 1e-12);
}

TEST(Pose, RpyRoundTrip) {
  Vec3 rpy(0.3, -0.5, 2.0);
  Pose p = Pose::from_xyz_rpy(Vec3::Zero(), rpy);
  EXPECT_NEAR((p.rpy() - rpy).norm(), 0, 1e-12);
  // yaw of 90 degrees turns x into y
  Pose yaw = Pose::from_xyz_rpy(Vec3::Zero(), Vec3(0, 0, M_PI / 2));
  EXPECT_NEAR((yaw.q * Vec3::UnitX() - Vec3::UnitY()).norm(), 0, 1e-12);
}
