// One sweep of a 2D laser scanner against the world's ray geometry: beam directions in the
// scanner's plane, first hits past what it ignores, ranges in REP 117's terms (+inf: no return
// within range_max, -inf: closer than range_min), then noise and dropouts. No ROS here.
#pragma once
#include <functional>
#include <random>
#include <vector>

#include "emulator/ray_view.hpp"

namespace laser_scanner {

struct ScanSpec {
  double fov = 4.71238898;  // rad, centred on the scanner's +x
  int beams = 541;
  double range_min = 0.05, range_max = 20.0;  // m
  double noise_sigma = 0;                     // m, Gaussian on every return
  double dropout = 0;                         // share of beams that return nothing (+inf)

  double angle_min() const { return -fov / 2; }
  double angle_increment() const { return beams > 1 ? fov / (beams - 1) : 0; }
};

// The ranges of one sweep from `pose` (the scanner's frame; beams in its x-y plane, from
// angle_min counter-clockwise). Hits on entities for which `ignored(id)` holds are passed
// through (the ray goes on from just beyond them).
std::vector<float> sweep(const emu::RayView& rays, const emu::Pose& pose, const ScanSpec& spec,
                         const std::function<bool(emu::EntityId)>& ignored, std::mt19937_64& rng);

// A safety field: a box ahead of the scanner, from its origin along +x, centred across.
struct Field {
  double length = 0, width = 0;  // m; length 0: no field
  bool contains(double range, double angle, double grow) const;
};

// Which of two fields a sweep has something in: 2 the protective one, 1 only the warning one,
// 0 neither. Both grow by `grow` m (a speed-dependent field).
int field_state(const std::vector<float>& ranges, const ScanSpec& spec, const Field& protective, const Field& warning,
                double grow);

}  // namespace laser_scanner
