#include "low_level_controller.hpp"

#include <algorithm>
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
  // A stream starts with this command, or starts again: after a lone target, a stop, another
  // cycle, or a break (late past what is carried on, so the arm braked on its path).
  const bool starts = period > 0 && (stream_period_ <= 0 || period != stream_period_);
  bool clamped = false;
  std::string which;
  for (size_t i = 0; i < t.size(); ++i)
    if (!servos_[i].set_target(t[i], period, starts)) {
      clamped = true;
      if (which.empty()) which = names_[i];
    }
  mode_ = Mode::Running;
  since_command_ = 0;
  if (starts) restarting_ = true;
  stream_period_ = period;
  // A stream's cycles count from its start; the commands of the frame that starts it (late ones,
  // caught up after a break) all count as its first cycle, or the stream would seem ahead of
  // the frames by all but one of them and never be led on again.
  stream_late_ = restarting_ || period <= 0 ? -period : stream_late_ - period;
  if (clamped) {
    clamped_pending_ = true;
    why = "target of joint '" + which + "' beyond its limits: clamped";
    return Verdict::Clamped;
  }
  return Verdict::Accepted;
}

bool LowLevelController::step(double dt) {
  restarting_ = false;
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
      stop_servos();
      stopped = true;
    } else if (stream_period_ > 0) {
      // where the stream heads by the end of this step, past its last command if that is late
      stream_late_ += dt;
      if (stream_late_ > kLeadCycles * stream_period_ + 1e-9) {
        brake_on_path(dt);  // late past what is carried on: the stream broke off
      } else {
        const double lead = std::max(stream_late_, 0.0);
        for (auto& s : servos_) s.lead_by(lead, dt);
      }
    }
  }
  if (mode_ != Mode::ProtectiveStop && dt > 0) advance_together(dt);
  return stopped;
}

// When a target asks more than a joint's speed or acceleration allows (a jump, or a lone target
// that came late), clamping each joint alone would take the tool off its path: the joints would
// arrive out of step. So every joint's wanted velocity is scaled by one factor, the largest that
// keeps all of them within their limits, and the arm stays on the line in joint space between
// where it is and where it was sent. Where no common factor exists (the path bends and the arm
// is fast: a joint near its turning point has passed its target while the others have not), the
// arm blends the velocity it has with the one wanted, the feasible blend nearest the wanted one
// (path_blend.hpp): it bends from the path's tangent onto its chord as the path does. Where not
// even a blend is within the limits, it brakes with all joints in step, as a path-keeping stop
// does: each joint's speed cut by the same ratio, so it carries on along the path it was on.
// (A stream whose command is late does not come here: its target is led on, see step.)
void LowLevelController::advance_together(double dt) {
  const size_t n = servos_.size();
  want_.resize(n);
  current_.resize(n);
  ranges_.resize(n);
  double lo = 0, hi = 1;
  double keep = 0;  // the least share of its speed every joint can brake to in this step
  for (size_t i = 0; i < n; ++i) {
    const JointServo& s = servos_[i];
    want_[i] = (s.target() - s.position()) / dt;  // there in this step
    const double w = want_[i], dv = s.limits().acceleration * dt, v0 = s.velocity();
    const double vmax = std::min(s.limits().velocity, s.braking_speed(dt));
    current_[i] = v0;
    ranges_[i] = {std::max(-vmax, v0 - dv), std::min(vmax, v0 + dv)};
    // Faster than it can brake to in one step: the one velocity left is braking as hard as it can.
    if (ranges_[i].lower > ranges_[i].upper) ranges_[i].lower = ranges_[i].upper = v0 > 0 ? v0 - dv : v0 + dv;
    if (std::abs(v0) > 0) keep = std::max(keep, 1 - dv / std::abs(v0));
    if (std::abs(w) < 1e-15) {
      if (std::abs(v0) > dv) lo = 2, hi = 0;  // it must brake: no common factor
      continue;
    }
    // k * w within the range
    double a = ranges_[i].lower / w, b = ranges_[i].upper / w;
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  if (lo <= hi) {
    for (size_t i = 0; i < n; ++i) servos_[i].advance(hi * want_[i], dt);
    return;
  }
  Blend blend;
  if (nearest_feasible_blend(current_, want_, ranges_, blend)) {
    for (size_t i = 0; i < n; ++i) servos_[i].advance(blend.of_current * current_[i] + blend.of_wanted * want_[i], dt);
    return;
  }
  for (auto& s : servos_) s.advance(keep * s.velocity(), dt);
}

// The stream broke off: the arm stops where it would by braking with all joints in step along the
// way it moves, as a path-keeping stop does (the joint slowest to stop sets the pace), rather
// than on the estimate it was led to, which it would reach at full speed, pass and come back to.
// The next command starts the stream again.
void LowLevelController::brake_on_path(double dt) {
  double stop_in = 0;
  for (const auto& s : servos_) stop_in = std::max(stop_in, std::abs(s.velocity()) / s.limits().acceleration);
  for (auto& s : servos_) s.brake_to(s.position() + s.velocity() * (stop_in + dt) / 2);
  stream_period_ = stream_late_ = 0;
}

void LowLevelController::stop_servos() {
  for (auto& s : servos_) s.hold();
  stream_period_ = stream_late_ = 0;
}

bool LowLevelController::protective_stop(const std::string& reason) {
  if (mode_ == Mode::ProtectiveStop) return false;
  mode_ = Mode::ProtectiveStop;
  stop_reason_ = reason;
  stop_servos();
  return true;
}

bool LowLevelController::reset(std::string& why) {
  if (mode_ != Mode::ProtectiveStop) {
    why = std::string("not in a protective stop (") + mode_name(mode_) + ")";
    return false;
  }
  stop_servos();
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
