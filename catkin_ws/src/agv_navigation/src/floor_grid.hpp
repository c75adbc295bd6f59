// The floor as the planner sees it: an occupancy grid and an AGV footprint checked against it.
#pragma once
#include <cstdint>
#include <vector>

namespace agvnav {

// A rectangle on the floor: centre, heading, full length (along the heading) and width.
struct Rect {
  double x = 0, y = 0, yaw = 0, length = 0, width = 0;
};
// Whether two rectangles overlap (separating axis test; touching counts as overlapping).
bool overlap(const Rect& a, const Rect& b);

struct FloorGrid {
  double origin_x = 0, origin_y = 0, resolution = 0.05;
  int width = 0, height = 0;
  std::vector<std::int8_t> cells;  // 0 free, 100 occupied, -1 unknown (treated as occupied)

  std::vector<float> clearance;  // m to the nearest occupied cell (after prepare())

  // Computes `clearance` (a chamfer distance transform): most footprint checks then need one
  // lookup, not one per cell the footprint covers.
  void prepare();
  bool occupied(double x, double y) const;
  double clearance_at(double x, double y) const;
  // The footprint (length x width, centred, inflated by `margin` on every side) at (x, y, yaw)
  // touches nothing: its outline and inside are sampled every cell.
  // Marks occupied every cell a rectangle (centred at x, y, turned by yaw) covers or touches: how
  // the planner adds what moves (parked AGVs) to the static map. prepare() again afterwards.
  void mark_rectangle(double x, double y, double yaw, double length, double width);
  bool footprint_free(double x, double y, double yaw, double length, double width, double margin) const;
  double min_x() const { return origin_x; }
  double min_y() const { return origin_y; }
  double max_x() const { return origin_x + width * resolution; }
  double max_y() const { return origin_y + height * resolution; }
};

}  // namespace agvnav
