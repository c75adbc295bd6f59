#include "drive.hpp"

#include <algorithm>
#include <cmath>

namespace agv {
namespace {
double clamp_abs(double v, double m, bool& clamped) {
  if (std::abs(v) > m) {
    clamped = true;
    return std::copysign(m, v);
  }
  return v;
}
double ramp(double now, double target, double max_step) { return now + std::clamp(target - now, -max_step, max_step); }
}  // namespace

std::string Drive::command(const Twist2& t, double now, bool& clamped) {
  clamped = false;
  if (!std::isfinite(t.vx) || !std::isfinite(t.vy) || !std::isfinite(t.wz)) {
    target_ = Twist2{};
    return "velocity command with a NaN or infinite value rejected; stopping";
  }
  Twist2 c;
  c.vx = clamp_abs(t.vx, lim_.max_speed.vx, clamped);
  c.vy = lim_.differential ? 0.0 : clamp_abs(t.vy, lim_.max_speed.vy, clamped);
  c.wz = clamp_abs(t.wz, lim_.max_speed.wz, clamped);
  target_ = c;
  last_cmd_ = now;
  timed_out_ = false;
  return "";
}

void Drive::cap(double v) {
  const double s = std::hypot(target_.vx, target_.vy);
  if (s <= v || s == 0) return;
  target_.vx *= v / s;
  target_.vy *= v / s;
}

void Drive::step(double t, double dt, double& x, double& y, double& yaw) {
  if (!timed_out_ && t - last_cmd_ > lim_.cmd_timeout) {
    timed_out_ = true;
    target_ = Twist2{};
  }
  now_.vx = ramp(now_.vx, target_.vx, lim_.max_accel.vx * dt);
  now_.vy = ramp(now_.vy, target_.vy, lim_.max_accel.vy * dt);
  now_.wz = ramp(now_.wz, target_.wz, lim_.max_accel.wz * dt);
  // exact for a constant twist over the step (an arc), not the Euler chord
  const double dth = now_.wz * dt;
  const double c = std::cos(yaw), s = std::sin(yaw);
  double dx = now_.vx * dt, dy = now_.vy * dt;
  if (std::abs(dth) > 1e-9) {
    const double k1 = std::sin(dth) / dth, k2 = (1 - std::cos(dth)) / dth;
    const double ex = k1 * dx - k2 * dy, ey = k2 * dx + k1 * dy;
    dx = ex;
    dy = ey;
  }
  x += c * dx - s * dy;
  y += s * dx + c * dy;
  yaw = std::remainder(yaw + dth, 2 * M_PI);
}

}  // namespace agv
