// One joint of the low-level controller: it follows a target within the joint's position,
// velocity and acceleration limits, braking in time to stop on a target that stands still.
// No ROS and no world: unit-tested on its own.
#pragma once

namespace emu::robot {

struct ServoLimits {
  bool limited = true;          // continuous joints have no position limits
  double lower = 0, upper = 0;  // position
  double velocity = 1;          // > 0
  double acceleration = 10;     // > 0
};

class JointServo {
 public:
  explicit JointServo(const ServoLimits& limits = {}, double position = 0);
  // A joint without position limits (continuous) still stops at this many rad (or m) either
  // way: a target of 1e308 is clamped as one beyond a limit is, not followed into overflow.
  static constexpr double kUnlimitedBound = 1e4;
  // A new target; returns false when it was beyond the position limits and got clamped.
  // `period`: the time this target is one step of a stream for (a control cycle), so the
  // stream's own speed is known, (target - previous target) / period, and kept for that long
  // however the frames fall: between two targets the servo moves on at the stream's speed
  // instead of braking as if each target were a place to stop. 0: the target's move over the
  // next step is its speed (a lone target, or a stream whose timing is not known).
  // `stream_starts`: this target begins a stream (or begins it again after a break), so the
  // step from the last one is no stream's step.
  bool set_target(double target, double period = 0, bool stream_starts = false);
  // The stream's time runs `lead` seconds past its last target (the next one is late): the
  // target is where the stream heads, its last targets carried on for that long, so the joint
  // keeps its pace instead of braking for it. 0: the last target itself.
  void lead_by(double lead, double dt);
  // Advances dt seconds. A streamed, feasible target is followed without lag (the target's own
  // speed since the last step is allowed for); a jump is braked for, so it stops on it.
  void step(double dt);
  void hold();  // stop where it stands: the target becomes the position
  // Brake to a stop at `target` (ahead, within reach): a target that stands, not one that jumped
  // there in this step (whose jump would count as its speed).
  void brake_to(double target);
  // The parts of step, for an arm that scales all its joints together (see
  // LowLevelController): the fastest speed from which this joint still stops on its target,
  // and moving at (about) v, which is still held within this joint's limits.
  double braking_speed(double dt) const;
  void advance(double v, double dt);
  double position() const { return position_; }
  double velocity() const { return velocity_; }
  double target() const { return target_; }
  const ServoLimits& limits() const { return limits_; }

 private:
  ServoLimits limits_;
  double position_ = 0, velocity_ = 0, target_ = 0, last_target_ = 0;
  double sent_ = 0;                 // the last target set (a led target is not one)
  double stream_period_ = 0;        // the last target's cycle; 0: a lone target
  int stream_points_ = 0;           // the stream's targets so far, up to 3 (a parabola's)
  double stream_velocity_ = 0;      // the stream's last step over its cycle, signed
  double stream_acceleration_ = 0;  // the change of that from the step before
  double stream_speed_ = 0;         // |the speed the target moves at| while stream_left_ > 0
  double stream_left_ = 0;          // s for which stream_speed_ holds
};

}  // namespace emu::robot
