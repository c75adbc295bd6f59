// The arm's serial chain in compiled form: forward kinematics and the geometric Jacobian.
//
// The URDF is parsed once, in Python (motion_control.kinematics.Chain); this is built from that
// chain's arrays, so there is one reading of the URDF and one meaning of "origin" and "axis".
// The arithmetic follows the Python reference step by step, in the same order, so both give
// the same joint targets to within rounding (the tests hold them to 1e-9).
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace kinematics_core {

using Pose = Eigen::Matrix4d;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

class Chain {
 public:
  // origins: each movable joint's fixed origin (fixed joints folded in); axes: unit axes;
  // revolute: false for prismatic; tool: the fixed transform from the last joint to the tool.
  Chain(std::vector<Pose> origins, std::vector<Eigen::Vector3d> axes, std::vector<bool> revolute, Pose tool);

  int joints() const { return static_cast<int>(origins_.size()); }

  // Joint frames (each after its origin, before its motion) into `frames` (resized to N), and
  // the tool pose. q has N values.
  Pose frames(const double* q, std::vector<Pose>& frames) const;
  Pose fk(const double* q) const;

  // The geometric Jacobian in the base frame, rows vx vy vz wx wy wz, from frames and tool.
  Jacobian jacobian(const std::vector<Pose>& frames, const Pose& tool) const;

 private:
  Pose motion(int i, double qi) const;

  std::vector<Pose> origins_;
  std::vector<Eigen::Vector3d> axes_;
  std::vector<bool> revolute_;
  Pose tool_;
  std::vector<Eigen::Matrix3d> outer_;  // a a^T per joint (Rodrigues' fixed parts)
  std::vector<Eigen::Matrix3d> cross_;  // [a]x per joint
};

}  // namespace kinematics_core
