#include "chain.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace kinematics_core {

Chain::Chain(std::vector<Pose> origins, std::vector<Eigen::Vector3d> axes, std::vector<bool> revolute, Pose tool)
    : origins_(std::move(origins)), axes_(std::move(axes)), revolute_(std::move(revolute)), tool_(tool) {
  if (origins_.empty() || axes_.size() != origins_.size() || revolute_.size() != origins_.size())
    throw std::invalid_argument("a chain needs one origin, axis and kind per movable joint, and at least one joint");
  for (const auto& a : axes_) {
    outer_.push_back(a * a.transpose());
    Eigen::Matrix3d c;
    c << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
    cross_.push_back(c);
  }
}

Pose Chain::motion(int i, double qi) const {
  Pose m = Pose::Identity();
  if (revolute_[i]) {
    // Rodrigues: R = I cos + (1 - cos) a a^T + sin [a]x
    const double c = std::cos(qi), s = std::sin(qi);
    m.topLeftCorner<3, 3>() = c * Eigen::Matrix3d::Identity() + (1 - c) * outer_[i] + s * cross_[i];
  } else {
    m.topRightCorner<3, 1>() = qi * axes_[i];
  }
  return m;
}

Pose Chain::frames(const double* q, std::vector<Pose>& frames) const {
  frames.resize(origins_.size());
  Pose t = Pose::Identity();
  for (int i = 0; i < joints(); ++i) {
    t = t * origins_[i];
    frames[i] = t;
    t = t * motion(i, q[i]);
  }
  return t * tool_;
}

Pose Chain::fk(const double* q) const {
  Pose t = Pose::Identity();
  for (int i = 0; i < joints(); ++i) t = t * origins_[i] * motion(i, q[i]);
  return t * tool_;
}

Jacobian Chain::jacobian(const std::vector<Pose>& frames, const Pose& tool) const {
  Jacobian j(6, joints());
  const Eigen::Vector3d end = tool.topRightCorner<3, 1>();
  for (int i = 0; i < joints(); ++i) {
    const Eigen::Vector3d z = frames[i].topLeftCorner<3, 3>() * axes_[i];
    if (revolute_[i]) {
      j.col(i).head<3>() = z.cross(end - frames[i].topRightCorner<3, 1>());
      j.col(i).tail<3>() = z;
    } else {
      j.col(i).head<3>() = z;
      j.col(i).tail<3>().setZero();
    }
  }
  return j;
}

}  // namespace kinematics_core
