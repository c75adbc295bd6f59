#include "low_level_controller.hpp"

#include <cmath>
#include <stdexcept>

namespace emu::robot {

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::Idle:
      return "idle";
    case Mode::Running:
      return "running";
    case Mode::ProtectiveStop:
      return "protective_stop";
  }
  return "?";
}

LowLevelController::LowLevelController(const ArmModel& arm, double acceleration, const std::vector<double>& initial,
                                       double watchdog_timeout)
    : watchdog_timeout_(watchdog_timeout) {
  if (!initial.empty() && initial.size() != arm.dof())
    throw std::invalid_argument("initial has " + std::to_string(initial.size()) + " values for " +
                                std::to_string(arm.dof()) + " joints");
  for (size_t i = 0; i < arm.dof(); ++i) {
    const ArmJoint& j = arm.joint_of_dof(i);
    ServoLimits l;
    l.limited = j.limited();
    l.lower = j.lower;
    l.upper = j.upper;
    l.velocity = j.velocity;
    l.acceleration = acceleration;
    const double q0 = initial.empty() ? 0.0 : initial[i];
    if (l.limited && (q0 < l.lower || q0 > l.upper))
      throw std::invalid_argument("initial position of joint '" + j.name + "' is outside its limits");
    servos_.emplace_back(l, q0);
    names_.push_back(j.name);
  }
}

LowLevelController::Verdict LowLevelController::command(const std::vector<double>& t, std::string& why, double period) {
  if (mode_ == Mode::ProtectiveStop) {
    why = "in a protective stop (" + stop_reason_ + "): call reset first";
    return Verdict::Rejected;
  }
  if (t.size() != servos_.size()) {
    why = std::to_string(t.size()) + " targets for " + std::to_string(servos_.size()) + " joints";
    return Verdict::Rejected;
  }
  for (size_t i = 0; i < t.size(); ++i)
    if (!std::isfinite(t[i])) {
      why = "target of joint '" + names_[i] + "' is not finite";
      return Verdict::Rejected;
    }
  bool clamped = false;
  std::string which;
  for (size_t i = 0; i < t.size(); ++i)
    if (!servos_[i].set_target(t[i], period)) {
      clamped = true;
      if (which.empty()) which = names_[i];
    }
  mode_ = Mode::Running;
  since_command_ = 0;
  if (clamped) {
    clamped_pending_ = true;
    why = "target of joint '" + which + "' beyond its limits: clamped";
    return Verdict::Clamped;
  }
  return Verdict::Accepted;
}

bool LowLevelController::step(double dt) {
  clamped_now_ = clamped_pending_;
  clamped_pending_ = false;
  bool stopped = false;
  if (mode_ == Mode::Running) {
    // Measured at the start of the step: a frame that brought a command starts at 0.
    const double silent = since_command_;
    since_command_ += dt;
    if (silent > watchdog_timeout_ + 1e-9) {
      mode_ = Mode::ProtectiveStop;
      stop_reason_ = "no command for " + std::to_string(int(std::round(silent * 1000))) + " ms (watchdog " +
                     std::to_string(int(std::round(watchdog_timeout_ * 1000))) + " ms)";
      for (auto& s : servos_) s.hold();
      stopped = true;
    }
  }
  if (mode_ != Mode::ProtectiveStop && dt > 0) advance_together(dt);
  return stopped;
}

// When a target asks more than a joint's speed or acceleration allows (a late or skipped
// command, a jump), clamping each joint alone would take the tool off its path: the joints
// would arrive out of step. So every joint's wanted velocity is scaled by one factor, the
// largest that keeps all of them within their limits, and the arm stays on the line in joint
// space between where it is and where it was sent. Where no common factor exists and the arm
// stands on its target or has passed it still moving (a stream's command came a frame or two
// late: every joint would have to stop or turn back), it brakes with all joints in step, as a
// path-keeping stop does: each joint's speed cut by the same ratio, so it carries on along the
// path it was on instead of leaving it, and heads for the target once it is slow enough for a
// common factor. Otherwise (a target ahead but nearer than one frame at this speed), each
// joint is held within its own limits, as near its target as they let it.
void LowLevelController::advance_together(double dt) {
  const size_t n = servos_.size();
  std::vector<double> want(n);
  double lo = 0, hi = 1;
  double keep = 0;     // the least share of its speed every joint can brake to in this step
  bool passed = true;  // every joint on its target, or moving away from it
  for (size_t i = 0; i < n; ++i) {
    const JointServo& s = servos_[i];
    want[i] = (s.target() - s.position()) / dt;  // there in this step
    const double w = want[i], dv = s.limits().acceleration * dt, v0 = s.velocity();
    const double vmax = std::min(s.limits().velocity, s.braking_speed(dt));
    if (std::abs(v0) > 0) keep = std::max(keep, 1 - dv / std::abs(v0));
    if (w * v0 > 0) passed = false;
    if (std::abs(w) < 1e-15) {
      if (std::abs(v0) > dv) lo = 2, hi = 0;  // it must brake: no common factor
      continue;
    }
    // k * w within [-vmax, vmax] and within [v0 - dv, v0 + dv]
    double a = std::max(-vmax, v0 - dv) / w, b = std::min(vmax, v0 + dv) / w;
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  if (lo > hi && passed) {
    for (auto& s : servos_) s.advance(keep * s.velocity(), dt);
    return;
  }
  const double k = lo <= hi ? hi : 1.0;
  for (size_t i = 0; i < n; ++i) servos_[i].advance(k * want[i], dt);
}

bool LowLevelController::protective_stop(const std::string& reason) {
  if (mode_ == Mode::ProtectiveStop) return false;
  mode_ = Mode::ProtectiveStop;
  stop_reason_ = reason;
  for (auto& s : servos_) s.hold();
  return true;
}

bool LowLevelController::reset(std::string& why) {
  if (mode_ != Mode::ProtectiveStop) {
    why = std::string("not in a protective stop (") + mode_name(mode_) + ")";
    return false;
  }
  for (auto& s : servos_) s.hold();
  mode_ = Mode::Idle;  // the watchdog arms again with the next command
  stop_reason_.clear();
  since_command_ = 0;
  why = "reset: idle, waiting for commands";
  return true;
}

std::vector<double> LowLevelController::positions() const {
  std::vector<double> v;
  for (const auto& s : servos_) v.push_back(s.position());
  return v;
}

std::vector<double> LowLevelController::velocities() const {
  std::vector<double> v;
  for (const auto& s : servos_) v.push_back(s.velocity());
  return v;
}

std::vector<double> LowLevelController::targets() const {
  std::vector<double> v;
  for (const auto& s : servos_) v.push_back(s.target());
  return v;
}

bool LowLevelController::moving() const {
  for (const auto& s : servos_)
    if (s.velocity() != 0 || s.position() != s.target()) return true;
  return false;
}

}  // namespace emu::robot
