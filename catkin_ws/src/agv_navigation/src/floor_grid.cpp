#include "floor_grid.hpp"

#include <cmath>

namespace agvnav {

bool FloorGrid::occupied(double x, double y) const {
  const int cx = int(std::floor((x - origin_x) / resolution)), cy = int(std::floor((y - origin_y) / resolution));
  if (cx < 0 || cy < 0 || cx >= width || cy >= height) return true;  // off the map
  return cells[size_t(cy) * width + cx] != 0;
}

bool FloorGrid::footprint_free(double x, double y, double yaw, double length, double wid, double margin) const {
  const double hl = length / 2 + margin, hw = wid / 2 + margin;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double step = resolution;  // every cell the footprint covers is sampled at least once
  const int nu = int(std::ceil(2 * hl / step)), nv = int(std::ceil(2 * hw / step));
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      const double u = -hl + 2 * hl * i / nu, v = -hw + 2 * hw * j / nv;
      if (occupied(x + c * u - s * v, y + s * u + c * v)) return false;
    }
  return true;
}

}  // namespace agvnav
