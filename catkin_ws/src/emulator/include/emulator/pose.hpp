// Rigid transforms used everywhere in the emulator: a position and a unit quaternion.
#pragma once
#include <Eigen/Geometry>
#include <string>

namespace emu {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

struct Pose {
  Vec3 p = Vec3::Zero();
  Quat q = Quat::Identity();

  Pose() = default;
  Pose(const Vec3& position, const Quat& orientation) : p(position), q(orientation) {}

  static Pose from_xyz_rpy(const Vec3& xyz, const Vec3& rpy);

  // this * other: `other` expressed in this frame, returned in the parent frame.
  Pose operator*(const Pose& o) const { return Pose(p + q * o.p, (q * o.q).normalized()); }
  Vec3 operator*(const Vec3& v) const { return p + q * v; }
  Pose inverse() const {
    Quat qi = q.conjugate();
    return Pose(-(qi * p), qi);
  }
  Vec3 rpy() const;
  bool finite() const { return p.allFinite() && q.coeffs().allFinite(); }
  std::string str() const;
};

}  // namespace emu
