// Poses between the core and geometry_msgs, for the ROS bridge and for device plugins.
#pragma once
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>

#include "emulator/pose.hpp"

namespace emu {

inline geometry_msgs::Pose to_msg(const Pose& p) {
  geometry_msgs::Pose m;
  m.position.x = p.p.x();
  m.position.y = p.p.y();
  m.position.z = p.p.z();
  m.orientation.x = p.q.x();
  m.orientation.y = p.q.y();
  m.orientation.z = p.q.z();
  m.orientation.w = p.q.w();
  return m;
}

inline geometry_msgs::Transform to_transform_msg(const Pose& p) {
  geometry_msgs::Transform t;
  t.translation.x = p.p.x();
  t.translation.y = p.p.y();
  t.translation.z = p.p.z();
  t.rotation.x = p.q.x();
  t.rotation.y = p.q.y();
  t.rotation.z = p.q.z();
  t.rotation.w = p.q.w();
  return t;
}

// An all-zero quaternion (an unset message) reads as the identity.
inline Pose from_msg(const geometry_msgs::Pose& m) {
  Quat q(m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z);
  if (q.coeffs().squaredNorm() == 0) q = Quat::Identity();
  return Pose(Vec3(m.position.x, m.position.y, m.position.z), q.normalized());
}

}  // namespace emu
