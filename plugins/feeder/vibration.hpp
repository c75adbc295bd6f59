// How a vibrating feeder's plate moves: an offset along one direction in the plate's frame, as
// a function of time. No ROS and no world: unit-tested on its own.
//
// The paper's feeder toggles its plate between two narrowly displaced poses every frame; that
// is the triangle pattern at half the frame rate. The plate then moves at a constant speed
// between the two poses during each frame, and that speed is what the parts on it feel.
#pragma once
#include <string>

#include "emulator/pose.hpp"

namespace emu::feeder {

enum class Pattern { Triangle, Sine };
bool parse_pattern(const std::string& s, Pattern& out);

struct Vibration {
  Vec3 direction = Vec3::UnitX();  // unit, in the plate's frame
  double amplitude = 0.001;        // m between the two extreme poses
  double frequency = 50;           // Hz: a full there-and-back period is 1 / frequency
  Pattern pattern = Pattern::Triangle;

  // 0 at rest, 1 at the far pose.
  double phase_offset(double t) const;
  // The plate's offset (plate frame) t seconds after it started.
  Vec3 offset(double t) const { return direction * (amplitude * phase_offset(t)); }
  // The constant velocity that takes the plate from offset(t0) to offset(t1).
  Vec3 velocity(double t0, double t1) const { return (offset(t1) - offset(t0)) / (t1 - t0); }
};

}  // namespace emu::feeder
