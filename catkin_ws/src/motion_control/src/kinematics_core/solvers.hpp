// The damped-least-squares step and the two loops built on it: the control cycle's tracking of
// a group of arms (one batch, one convergence test for all, as the Python reference does) and
// the planner's inverse kinematics (each arm on its own).
#pragma once

#include <vector>

#include "chain.hpp"
#include "pose.hpp"

namespace kinematics_core {

// dq = J^T (J J^T + lambda^2 I)^-1 dx, lambda rising as the manipulability falls below w0 (see
// motion_control.kinematics.DampedLeastSquares for why, and for the error-scaled damping).
struct DampedLeastSquares {
  double w0 = 0.01, lambda_max = 0.05, error_ref = 0.01;

  Eigen::VectorXd step(const Jacobian& j, const Twist& dx) const;
};

// What one arm of a tracked group ends the cycle with.
struct Tracked {
  Eigen::VectorXd q;
  Pose tool;
  double position_error = 0, angle_error = 0;
};

// Up to `iterations` DLS steps from q0 toward target for every arm of the group, stopping early
// once every arm's error is below converge_tol in every component; then each arm's step scaled
// down so that no joint moves more than max_dq (per joint: the speed limit times the cycle).
std::vector<Tracked> track(const Chain& chain, const std::vector<Eigen::VectorXd>& q0, const std::vector<Pose>& target,
                           const DampedLeastSquares& dls, int iterations, double converge_tol,
                           const Eigen::VectorXd& max_dq);

struct Solution {
  Eigen::VectorXd q;
  bool converged = false;
  double position_error = 0, angle_error = 0;
};

// Joint values reaching `target` from q0, each step capped at max_step rad per joint.
Solution solve_ik(const Chain& chain, const Pose& target, Eigen::VectorXd q, const DampedLeastSquares& dls,
                  double tol_pos, double tol_rot, int iterations, double max_step);

}  // namespace kinematics_core
