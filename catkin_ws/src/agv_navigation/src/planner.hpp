// Path planning for an AGV footprint on the floor grid with OMPL: SE(2) for omnidirectional
// AGVs, Reeds-Shepp curves for differential ones; then shortened and smoothed.
#pragma once
#include <string>
#include <vector>

#include "floor_grid.hpp"

namespace agvnav {

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

struct PlanRequest {
  Pose2 start, goal;
  double length = 0.9, width = 0.6, margin = 0.05;
  bool differential = false;
  double turning_radius = 0.5;  // Reeds-Shepp
  double time_limit = 1.0;      // s
  double spacing = 0.05;        // m between the returned poses
};

struct PlanResult {
  bool ok = false;
  std::string message;
  std::vector<Pose2> poses;
  double length = 0;
};

PlanResult plan(const FloorGrid& grid, const PlanRequest& req);

}  // namespace agvnav
