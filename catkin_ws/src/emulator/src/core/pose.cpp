#include "emulator/pose.hpp"

#include <cmath>
#include <cstdio>

namespace emu {

Pose Pose::from_xyz_rpy(const Vec3& xyz, const Vec3& rpy) {
  // Fixed-axis roll, pitch, yaw (the URDF and tf convention): R = Rz(yaw) Ry(pitch) Rx(roll).
  Quat q = Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
           Eigen::AngleAxisd(rpy.x(), Vec3::UnitX());
  return Pose(xyz, q.normalized());
}

Vec3 Pose::rpy() const {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  double roll = std::atan2(r(2, 1), r(2, 2));
  double yaw = std::atan2(r(1, 0), r(0, 0));
  return Vec3(roll, pitch, yaw);
}

std::string Pose::str() const {
  char buf[160];
  Vec3 a = rpy();
  std::snprintf(buf, sizeof buf, "xyz [%.4f %.4f %.4f] rpy [%.4f %.4f %.4f]", p.x(), p.y(), p.z(), a.x(), a.y(), a.z());
  return buf;
}

}  // namespace emu
