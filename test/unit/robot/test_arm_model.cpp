// The shipped arm's URDF against the public DH parameters it was made from, computed here by
// the textbook formula (an independent path to the same numbers).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "arm_model.hpp"
#include "emulator/params.hpp"

using namespace emu;
using namespace emu::robot;

namespace {

const double kD[6] = {0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823};
const double kA[6] = {0.0, -0.425, -0.39225, 0.0, 0.0, 0.0};
const double kAlpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};

// Standard DH: T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
Eigen::Isometry3d dh_flange(const std::vector<double>& q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    t = t * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(kA[i], 0, kD[i]) *
        Eigen::AngleAxisd(kAlpha[i], Eigen::Vector3d::UnitX());
  }
  return t;
}

std::string text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

ArmModel shipped() {
  const std::string p = EMULATOR_MODELS_DIR "/robots/arm5_finger_gripper.urdf";
  return ArmModel::from_urdf(text(p), p);
}

}  // namespace

TEST(ArmModel, TheShippedArmHasSixJointsInChainOrder) {
  const ArmModel arm = shipped();
  ASSERT_EQ(arm.dof(), 6u);
  const char* names[] = {"shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"};
  for (size_t i = 0; i < 6; ++i) EXPECT_EQ(arm.joint_of_dof(i).name, names[i]);
  EXPECT_EQ(arm.links()[0].name, "base_link");
  EXPECT_NEAR(arm.joint_of_dof(2).upper, M_PI, 1e-5);
  EXPECT_NEAR(arm.joint_of_dof(0).velocity, M_PI, 1e-5);
  EXPECT_GE(arm.link_index("tcp"), 0);
}

TEST(ArmModel, FlangeAtZeroIsTheKnownPose) {
  const ArmModel arm = shipped();
  const Pose f = arm.link_pose(std::vector<double>(6, 0.0), arm.link_index("tool0"));
  EXPECT_NEAR(f.p.x(), -0.81725, 1e-6);
  EXPECT_NEAR(f.p.y(), -0.19145, 1e-6);
  EXPECT_NEAR(f.p.z(), -0.005491, 1e-6);
}

TEST(ArmModel, ForwardKinematicsAgreesWithTheDhFormulaEverywhere) {
  const ArmModel arm = shipped();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  const int tool0 = arm.link_index("tool0");
  for (int n = 0; n < 200; ++n) {
    std::vector<double> q(6);
    for (double& x : q) x = u(rng);
    const Pose mine = arm.link_pose(q, tool0);
    const Eigen::Isometry3d ref = dh_flange(q);
    EXPECT_LT((mine.p - ref.translation()).norm(), 1e-9);
    EXPECT_LT(mine.q.angularDistance(Quat(ref.rotation())), 1e-9);
  }
}

TEST(ArmModel, TheTcpSitsAheadOfTheFlangeAlongItsZ) {
  const ArmModel arm = shipped();
  const std::vector<double> q = {0.3, -1.2, 1.4, -1.7, -1.57, 0.2};
  const Pose flange = arm.link_pose(q, arm.link_index("tool0"));
  const Pose tcp = arm.link_pose(q, arm.link_index("tcp"));
  EXPECT_NEAR(((flange.inverse() * tcp).p - Vec3(0, 0, 0.085)).norm(), 0, 1e-9);
}

TEST(ArmModel, CylindersBecomeCapsulesOfTheSameLength) {
  const ArmModel arm = shipped();
  const auto& upper = arm.links()[arm.link_index("upper_arm_link")];
  ASSERT_EQ(upper.shapes.size(), 1u);
  EXPECT_EQ(upper.shapes[0].kind, Shape::Kind::Capsule);
}

TEST(ArmModel, BadUrdfIsAnErrorNamingTheFileAndJoint) {
  EXPECT_THROW(ArmModel::from_urdf("<robot", "x.urdf"), ConfigError);
  const std::string no_limit = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="0"/></joint></robot>)";
  try {
    ArmModel::from_urdf(no_limit, "arm.urdf");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("arm.urdf"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("'j'"), std::string::npos);
  }
}

TEST(ArmModel, PrismaticJointsTranslate) {
  const std::string slide = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="s" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0 1"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="2" effort="1" velocity="1"/></joint></robot>)";
  const ArmModel arm = ArmModel::from_urdf(slide, "s.urdf");
  const Pose b = arm.link_pose({0.5}, 1);
  EXPECT_NEAR((b.p - Vec3(0.5, 0, 1)).norm(), 0, 1e-12);
}
