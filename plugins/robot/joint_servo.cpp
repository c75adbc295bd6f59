#include "joint_servo.hpp"

#include <algorithm>
#include <cmath>

namespace emu::robot {

JointServo::JointServo(const ServoLimits& limits, double position)
    : limits_(limits), position_(position), target_(position), last_target_(position) {}

bool JointServo::set_target(double target, double period) {
  double t = target;
  if (limits_.limited)
    t = std::clamp(t, limits_.lower, limits_.upper);
  else
    t = std::clamp(t, -kUnlimitedBound, kUnlimitedBound);
  if (period > 0) {
    // a jump is no stream: its speed is capped by what the joint can do
    stream_speed_ = std::min(std::abs(t - target_) / period, limits_.velocity);
    stream_left_ = period;
  } else {
    stream_left_ = 0;
  }
  target_ = t;
  return t == target;
}

void JointServo::hold() {
  target_ = last_target_ = position_;
  velocity_ = 0;
  stream_left_ = 0;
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
  // Land exactly on a target it reaches, rather than a rounding error beside it.
  if ((error > 0 && p > target_) || (error < 0 && p < target_) || std::abs(target_ - p) < 1e-12) p = target_;
  velocity_ = (p - position_) / dt;
  position_ = p;
}

void JointServo::step(double dt) {
  if (!(dt > 0)) return;
  const double brake = braking_speed(dt);
  advance(std::clamp((target_ - position_) / dt, -brake, brake), dt);
}

}  // namespace emu::robot
