#include "pose.hpp"

#include <algorithm>
#include <cmath>

namespace kinematics_core {

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& r) {
  const double cos_angle = std::clamp((r.trace() - 1) / 2, -1.0, 1.0);
  const double angle = std::acos(cos_angle);
  const Eigen::Vector3d v(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  if (angle < 1e-6) return v / 2;  // first order: R ~ I + [w]x
  if (angle <= M_PI - 1e-4) return v * (angle / (2 * std::sin(angle)));
  // sin ~ 0 loses the axis; take it from the symmetric part R + I = 2 a a^T (1 - cos) ~ 2 a a^T
  const Eigen::Matrix3d m = (r + Eigen::Matrix3d::Identity()) / 2;
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (m(i, i) > m(k, k)) k = i;
  Eigen::Vector3d axis = m.col(k) / std::sqrt(std::max(m(k, k), 1e-12));
  if (axis.dot(v) < 0) axis = -axis;
  return axis * angle;
}

Twist pose_error(const Eigen::Matrix4d& current, const Eigen::Matrix4d& target) {
  Twist e;
  e.head<3>() = target.topRightCorner<3, 1>() - current.topRightCorner<3, 1>();
  e.tail<3>() = rotation_log(target.topLeftCorner<3, 3>() * current.topLeftCorner<3, 3>().transpose());
  return e;
}

namespace {

constexpr double kHalfTurnDot = 1e-12;  // motion_control.interpolator.HALF_TURN_DOT

// Spherical interpolation of unit quaternions, the short way round.
Eigen::Vector4d slerp(const Eigen::Vector4d& q0, Eigen::Vector4d q1, double u) {
  double dot = q0.dot(q1);
  // q and -q are the same rotation: take the nearer one. A half turn is as near either way, and
  // its dot is a rounding's width from 0 whose sign differs between two ways of summing (this
  // and numpy's): within kHalfTurnDot both keep q1, so both turn the same way round.
  if (dot < -kHalfTurnDot) q1 = -q1;
  dot = std::clamp(std::abs(dot), -1.0, 1.0);
  const double theta = std::acos(dot);
  const double s = std::sin(theta);
  const bool near = s < 1e-9;  // same orientation: the weights' limit is linear
  const double w0 = near ? 1 - u : std::sin((1 - u) * theta) / s;
  const double w1 = near ? u : std::sin(u * theta) / s;
  const Eigen::Vector4d q = w0 * q0 + w1 * q1;
  return q / q.norm();
}

Eigen::Matrix3d quaternion_matrix(Eigen::Vector4d q) {
  q /= q.norm();
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  Eigen::Matrix3d m;
  m << 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),  //
      2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),   //
      2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y);
  return m;
}

}  // namespace

Eigen::Matrix4d line_pose(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector4d& q0,
                          const Eigen::Vector4d& q1, double u) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Zero();
  out.topLeftCorner<3, 3>() = quaternion_matrix(slerp(q0, q1, u));
  out.topRightCorner<3, 1>() = p0 + u * (p1 - p0);
  out(3, 3) = 1.0;
  return out;
}

}  // namespace kinematics_core
