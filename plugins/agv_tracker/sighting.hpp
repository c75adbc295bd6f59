// What a ceiling camera tracking AGVs' LEDs sees, without ROS and without the world: whether a
// point is in its view, the pose it reports for an AGV (its calibration error and noise), and
// the pictures on their way out (its latency). Unit-tested on its own.
#pragma once
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "emulator/pose.hpp"

namespace agv_tracker {

struct Camera {
  emu::Pose pose;                   // it looks along its frame's -z (down, for a ceiling camera)
  double fov_x = 1.2, fov_y = 0.9;  // rad, full angles across its x and y
  double range = 20;                // m along its axis
  bool sees(const emu::Vec3& world_point) const;
};

// A planar pose in the world: x, y, yaw.
struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

// The camera's calibration error: the picture shifted by dx, dy and turned by dyaw about the
// camera's nadir (the point of the floor under its centre), as a misplaced camera shows it.
struct Calibration {
  double dx = 0, dy = 0, dyaw = 0;
  Pose2 apply(const Pose2& p, const emu::Vec3& nadir) const;
};

struct Noise {
  double pos_sigma = 0, yaw_sigma = 0;  // m, rad: Gaussian on every sighting
  double dropout = 0;                   // share of sightings lost
};

struct Sighting {
  std::string agv;
  Pose2 pose;
};

struct Picture {
  double taken = 0, due = 0;  // sim time it was taken, and when it is out (taken + latency)
  std::vector<Sighting> seen;
};

// True poses in, what the tracker reports out: calibration, then noise, then dropouts, all
// drawn from `rng` in the order given (a seed repeats a run).
std::vector<Sighting> report(const std::vector<Sighting>& truth, const Calibration& cal, const emu::Vec3& nadir,
                             const Noise& noise, std::mt19937_64& rng);

// Pictures in the order they were taken; out() gives those whose latency has passed.
class Outbox {
 public:
  void add(Picture p) { pending_.push_back(std::move(p)); }
  std::vector<Picture> out(double now);
  void clear() { pending_.clear(); }

 private:
  std::deque<Picture> pending_;
};

}  // namespace agv_tracker
