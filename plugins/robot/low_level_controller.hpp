// The robot's low-level controller as a real one behaves, whatever interface the targets come
// over (UDP or ROS): joint servos within limits, a watchdog that enters a protective stop when
// targets stop arriving, and a reset to leave it. No ROS, no sockets: unit-tested on its own.
#pragma once
#include <string>
#include <vector>

#include "arm_model.hpp"
#include "joint_servo.hpp"
#include "path_blend.hpp"
#include "udp_protocol.hpp"

namespace emu::robot {

using Mode = udp::Mode;
const char* mode_name(Mode m);

class LowLevelController {
 public:
  LowLevelController(const ArmModel& arm, double acceleration, const std::vector<double>& initial,
                     double watchdog_timeout);

  enum class Verdict { Accepted, Clamped, Rejected };
  // Joint targets for the next frame. Rejected (with why) when the count is wrong, a value is
  // NaN or infinite, or the arm is in a protective stop; Clamped when beyond position limits.
  // `period`: the control cycle the targets are one step of (a streamed command), or 0 (a lone
  // target); see JointServo::set_target.
  Verdict command(const std::vector<double>& targets, std::string& why, double period = 0);
  // Advances dt seconds of sim time: the watchdog, then the servos. True when the protective
  // stop began in this step (its reason in stop_reason()).
  bool step(double dt);
  // A stream's cycles run on whether or not their commands came in time. While the next command
  // is late, the last one is carried on at the stream's speed, for at most this many cycles
  // (as many as the robot keeps for late commands): the arm keeps its path and its pace through
  // the gap, where braking and catching up would cut the path's corner. Late commands, when
  // they come, take the place of the estimate. A stream that ends is held at its last target
  // by its client (each cycle sends it) or stopped by the watchdog.
  static constexpr double kLeadCycles = 2;
  bool reset(std::string& why);  // leaves a protective stop; false (with why) when not in one
  // A protective stop for a reason outside the controller (a breakdown); false if in one already.
  bool protective_stop(const std::string& reason);

  Mode mode() const { return mode_; }
  const std::string& stop_reason() const { return stop_reason_; }
  size_t dof() const { return servos_.size(); }
  std::vector<double> positions() const;
  std::vector<double> velocities() const;
  std::vector<double> targets() const;  // where the servos are headed
  bool clamped_this_step() const { return clamped_now_; }
  bool moving() const;

 private:
  void advance_together(double dt);
  void stop_servos();  // each where it stands, and no stream
  void brake_on_path(double dt);

  std::vector<JointServo> servos_;
  std::vector<std::string> names_;
  Mode mode_ = Mode::Idle;
  double watchdog_timeout_;
  double since_command_ = 0;
  double stream_period_ = 0;  // the last command's cycle (0: a lone target, never led)
  double stream_late_ = 0;    // s the stream's time is past its last command's cycle
  bool restarting_ = false;   // this frame's commands started the stream
  bool clamped_now_ = false, clamped_pending_ = false;
  std::string stop_reason_;
  std::vector<double> want_, current_;  // advance_together's, kept from step to step
  std::vector<VelocityRange> ranges_;
};

}  // namespace emu::robot
