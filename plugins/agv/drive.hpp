// The AGV's low level, as a real one has it: a velocity controller with acceleration and speed
// limits and a command watchdog, and planar motion integration. No ROS (unit-tested).
#pragma once
#include <string>

#include "emulator/pose.hpp"

namespace agv {

using emu::Vec3;

struct Twist2 {
  double vx = 0, vy = 0, wz = 0;  // in the AGV frame
};

struct DriveLimits {
  Twist2 max_speed{1.0, 1.0, 1.0};  // m/s, m/s, rad/s
  Twist2 max_accel{0.5, 0.5, 1.0};  // m/s^2, m/s^2, rad/s^2
  double cmd_timeout = 0.5;         // s without a command: stop
  bool differential = false;        // a differential drive has no vy
};

class Drive {
 public:
  explicit Drive(DriveLimits limits) : lim_(limits) {}
  // A new target, in the AGV frame. Returns "" or why it was refused (NaN or infinite values:
  // then the AGV stops, as a drive that receives garbage does). Values beyond the limits are
  // clamped; `clamped` says so.
  std::string command(const Twist2& target, double now, bool& clamped);
  void stop() { target_ = Twist2{}; }
  void halt() { target_ = now_ = Twist2{}; }  // at once (a bumper)
  // The target's linear speed held to at most `v` (a safety field's reduced speed).
  void cap(double v);
  // Advances by dt at time `t`: the watchdog, the ramps toward the target, and the pose.
  void step(double t, double dt, double& x, double& y, double& yaw);
  const Twist2& velocity() const { return now_; }
  const Twist2& target() const { return target_; }
  bool timed_out() const { return timed_out_; }
  const DriveLimits& limits() const { return lim_; }

 private:
  DriveLimits lim_;
  Twist2 target_, now_;
  double last_cmd_ = -1e300;
  bool timed_out_ = true;
};

}  // namespace agv
