#include "joint_servo.hpp"

#include <algorithm>
#include <cmath>

namespace emu::robot {

JointServo::JointServo(const ServoLimits& limits, double position)
    : limits_(limits), position_(position), target_(position), last_target_(position), sent_(position) {}

namespace {
double within(const ServoLimits& l, double x) {
  return l.limited ? std::clamp(x, l.lower, l.upper)
                   : std::clamp(x, -JointServo::kUnlimitedBound, JointServo::kUnlimitedBound);
}
}  // namespace

bool JointServo::set_target(double target, double period, bool stream_starts) {
  const double t = within(limits_, target);
  if (period > 0) {
    // The stream's speed is from target to target as sent, whether or not the servo led
    // between them; its change from the step before. Neither is known from a stream's first
    // target (after a pause, a lone target or a stop, the step from the last one spans more
    // than a cycle), nor the change from its second. A jump is no stream: its speed and its
    // change are capped by what the joint can do.
    stream_points_ = stream_starts || stream_period_ != period ? 1 : std::min(stream_points_ + 1, 3);
    const double v = stream_points_ >= 2 ? std::clamp((t - sent_) / period, -limits_.velocity, limits_.velocity) : 0;
    const double a = stream_points_ >= 3 ? (v - stream_velocity_) / period : 0;
    stream_acceleration_ = std::clamp(a, -limits_.acceleration, limits_.acceleration);
    stream_velocity_ = v;
    stream_speed_ = std::abs(v);
    stream_left_ = period;
  } else {
    stream_points_ = 0;
    stream_left_ = 0;
  }
  stream_period_ = period;
  target_ = sent_ = t;
  return t == target;
}

void JointServo::lead_by(double lead, double dt) {
  if (!(lead > 0) || !(stream_period_ > 0)) {
    target_ = sent_;
    return;
  }
  // The parabola through the stream's last three targets, on past the last: off the stream's
  // path by its jerk's share alone, where a straight line would be off by its acceleration's.
  // A joint whose stream stands (its last two targets the same: a motion that ended, or a joint
  // it does not move) stands: its slowing down to that is over, not to be carried on backwards.
  // (A motion's last slowing step, if late, is carried on as the parabola says: it may turn back
  // by up to a (L^2 + L T) / 2 - v L until the last target comes: 7e-5 rad in the line test's
  // ending at 1.2 rad/s^2, 3e-3 rad at the 15 rad/s^2 limit. A joint at its position limit
  // stops there while the others lead on.)
  const double v = stream_velocity_, a = stream_acceleration_, T = stream_period_, t = v == 0 ? 0 : lead;
  target_ = within(limits_, sent_ + v * t + a * (t * t + t * T) / 2);
  stream_speed_ = std::min(std::abs(v + a * (t + T / 2)), limits_.velocity);
  stream_left_ = std::max(stream_left_, dt);
}

void JointServo::hold() {
  brake_to(position_);
  velocity_ = 0;
}

void JointServo::brake_to(double target) {
  target_ = last_target_ = sent_ = within(limits_, target);
  stream_left_ = stream_period_ = 0;
  stream_points_ = 0;
}

double JointServo::braking_speed(double dt) const {
  const double error = target_ - position_;
  // The speed the target itself moves at: a streamed trajectory is followed at that speed,
  // plus what braking allows for the remaining error, so that a jump is approached without
  // overshoot and a moving target without lag. The braking speed is the fastest from which
  // stepping down by acceleration * dt each step still stops on the target:
  // v^2 / 2a + v dt / 2 <= |error|.
  const double target_speed = stream_left_ > 0 ? stream_speed_ : std::abs(target_ - last_target_) / dt;
  const double a = limits_.acceleration;
  const double brake = target_speed + a * (std::sqrt(dt * dt / 4 + 2 * std::abs(error) / a) - dt / 2);
  return brake;
}

void JointServo::advance(double v, double dt) {
  const double error = target_ - position_;
  last_target_ = target_;
  stream_left_ = std::max(0.0, stream_left_ - dt);
  v = std::clamp(v, velocity_ - limits_.acceleration * dt, velocity_ + limits_.acceleration * dt);
  v = std::clamp(v, -limits_.velocity, limits_.velocity);
  double p = position_ + v * dt;
  if (limits_.limited) p = std::clamp(p, limits_.lower, limits_.upper);
  // Land exactly on a target it reaches, rather than a rounding error beside it. A joint that
  // stands on its target within rounding is not landing: it moves on as the arm moves it, or
  // joints a rounding error before and after their targets would part.
  const bool reaches = std::abs(error) > 1e-12 && ((error > 0 && p > target_) || (error < 0 && p < target_));
  if (reaches || std::abs(target_ - p) < 1e-12) p = target_;
  velocity_ = (p - position_) / dt;
  position_ = p;
}

void JointServo::step(double dt) {
  if (!(dt > 0)) return;
  const double brake = braking_speed(dt);
  advance(std::clamp((target_ - position_) / dt, -brake, brake), dt);
}

}  // namespace emu::robot
