// Pose arithmetic of the controller: the error twist between two tool poses, and the pose of a
// straight-line move at a path fraction (position lerped, orientation slerped).
#pragma once

#include <Eigen/Dense>

namespace kinematics_core {

using Twist = Eigen::Matrix<double, 6, 1>;

// The rotation vector (axis times angle, angle in [0, pi]) of a rotation matrix.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& r);

// The twist that takes `current` to `target` (both in the base frame): the position
// difference, then the rotation vector of target * current^T.
Twist pose_error(const Eigen::Matrix4d& current, const Eigen::Matrix4d& target);

// The pose at fraction u of the line from (p0, q0) to (p1, q1); quaternions are (x, y, z, w).
Eigen::Matrix4d line_pose(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector4d& q0,
                          const Eigen::Vector4d& q1, double u);

}  // namespace kinematics_core
