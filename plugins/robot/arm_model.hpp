// An arm as the low-level controller knows it: the links and joints of a URDF, with limits and
// geometry, and forward kinematics. No ROS and no world: unit-tested on its own.
#pragma once
#include <string>
#include <vector>

#include "emulator/pose.hpp"
#include "emulator/shape.hpp"

namespace emu::robot {

struct ArmJoint {
  enum class Kind { Revolute, Continuous, Prismatic, Fixed };
  std::string name;
  Kind kind = Kind::Fixed;
  int parent_link = -1, child_link = -1;
  Pose origin;                  // child frame in the parent link's frame at position 0
  Vec3 axis = Vec3::UnitZ();    // in the joint (child) frame
  double lower = 0, upper = 0;  // position limits (none for continuous)
  double velocity = 0;          // speed limit (rad/s or m/s)
  int index = -1;               // position in the joint vector; -1 for fixed joints
  bool limited() const { return kind == Kind::Revolute || kind == Kind::Prismatic; }
};

struct ArmLink {
  std::string name;
  int parent_joint = -1;      // -1: the root (base) link
  std::vector<Shape> shapes;  // collision geometry in the link frame
  std::vector<Shape> visual;
  std::string color;  // of the first visual's material, as r,g,b, or ""
};

class ArmModel {
 public:
  // Parses URDF text; throws ConfigError naming `source` and what is wrong. Cylinders are
  // collided as capsules of the same radius and overall length (ODE's cylinder collides
  // poorly with thin boxes and not at all with other cylinders).
  static ArmModel from_urdf(const std::string& urdf_text, const std::string& source);

  const std::string& name() const { return name_; }
  const std::vector<ArmLink>& links() const { return links_; }  // root first, parents before children
  const std::vector<ArmJoint>& joints() const { return joints_; }
  const std::vector<int>& movable() const { return movable_; }  // joint ids in joint-vector order
  size_t dof() const { return movable_.size(); }
  int link_index(const std::string& name) const;  // -1 if none
  const ArmJoint& joint_of_dof(size_t i) const { return joints_[movable_[i]]; }

  // The pose of every link in the root link's frame, for joint positions q (size dof()).
  void forward(const std::vector<double>& q, std::vector<Pose>& link_poses) const;
  Pose link_pose(const std::vector<double>& q, int link) const;

 private:
  std::string name_;
  std::vector<ArmLink> links_;
  std::vector<ArmJoint> joints_;
  std::vector<int> movable_;
};

}  // namespace emu::robot
