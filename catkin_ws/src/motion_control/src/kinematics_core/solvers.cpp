#include "solvers.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kinematics_core {

Eigen::VectorXd DampedLeastSquares::step(const Jacobian& j, const Twist& dx) const {
  Eigen::Matrix<double, 6, 6> jjt = j * j.transpose();
  const double w = std::sqrt(std::abs(jjt.determinant()));
  const double ratio = std::clamp(w / w0, 0.0, 1.0);
  double lam2 = lambda_max * lambda_max * (1 - ratio) * (1 - ratio);
  if (error_ref != 0) lam2 *= std::min(1.0, dx.norm() / error_ref);
  jjt.diagonal().array() += lam2;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> chol(jjt);
  if (chol.info() != Eigen::Success)
    throw std::domain_error("damped least squares: J J^T + lambda^2 I is not positive definite");
  return j.transpose() * chol.solve(dx);
}

std::vector<Tracked> track(const Chain& chain, const std::vector<Eigen::VectorXd>& q0, const std::vector<Pose>& target,
                           const DampedLeastSquares& dls, int iterations, double converge_tol,
                           const Eigen::VectorXd& max_dq) {
  const size_t arms = q0.size();
  std::vector<Eigen::VectorXd> q = q0;
  std::vector<Pose> frames;
  std::vector<Pose> tools(arms);
  std::vector<Twist> errors(arms);
  std::vector<std::vector<Pose>> all_frames(arms);
  for (int it = 0; it < iterations; ++it) {
    bool converged = true;
    for (size_t a = 0; a < arms; ++a) {
      tools[a] = chain.frames(q[a].data(), all_frames[a]);
      errors[a] = pose_error(tools[a], target[a]);
      converged = converged && (errors[a].array().abs() < converge_tol).all();
    }
    if (converged) break;
    for (size_t a = 0; a < arms; ++a) q[a] += dls.step(chain.jacobian(all_frames[a], tools[a]), errors[a]);
  }
  std::vector<Tracked> out(arms);
  for (size_t a = 0; a < arms; ++a) {
    // never ask more than the joints' speed limit: the robot would clamp or lag
    const Eigen::VectorXd dq = q[a] - q0[a];
    const double over = (dq.array().abs() / max_dq.array()).maxCoeff();
    Tracked& t = out[a];
    t.q = q0[a] + dq / std::max(over, 1.0);
    t.tool = chain.fk(t.q.data());
    const Twist e = pose_error(t.tool, target[a]);
    t.position_error = e.head<3>().norm();
    t.angle_error = e.tail<3>().norm();
  }
  return out;
}

Solution solve_ik(const Chain& chain, const Pose& target, Eigen::VectorXd q, const DampedLeastSquares& dls,
                  double tol_pos, double tol_rot, int iterations, double max_step) {
  std::vector<Pose> frames;
  Solution s;
  for (int it = 0; it < iterations; ++it) {
    const Pose tool = chain.frames(q.data(), frames);
    const Twist e = pose_error(tool, target);
    s.position_error = e.head<3>().norm();
    s.angle_error = e.tail<3>().norm();
    if (s.position_error < tol_pos && s.angle_error < tol_rot) {
      s.q = q;
      s.converged = true;
      return s;
    }
    // far from the goal a full Newton step overshoots into another branch of the arm
    Eigen::VectorXd dq = dls.step(chain.jacobian(frames, tool), e);
    const double biggest = dq.array().abs().maxCoeff();
    dq *= std::min(1.0, max_step / std::max(biggest, 1e-12));
    q += dq;
  }
  const Twist e = pose_error(chain.fk(q.data()), target);
  s.q = q;
  s.position_error = e.head<3>().norm();
  s.angle_error = e.tail<3>().norm();
  s.converged = s.position_error < tol_pos && s.angle_error < tol_rot;
  return s;
}

}  // namespace kinematics_core
