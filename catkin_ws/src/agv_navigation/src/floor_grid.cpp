#include "floor_grid.hpp"

#include <algorithm>
#include <cmath>

namespace agvnav {

bool overlap(const Rect& a, const Rect& b) {
  // the rectangles are apart when, along one of the four edge normals, their projections are
  const Rect* r[2] = {&a, &b};
  const double dx = b.x - a.x, dy = b.y - a.y;
  for (const Rect* axis_of : r)
    for (int k = 0; k < 2; ++k) {
      const double ax = k ? -std::sin(axis_of->yaw) : std::cos(axis_of->yaw);
      const double ay = k ? std::cos(axis_of->yaw) : std::sin(axis_of->yaw);
      double reach = 0;
      for (const Rect* q : r) {
        const double c = std::cos(q->yaw), s = std::sin(q->yaw);
        reach += q->length / 2 * std::abs(c * ax + s * ay) + q->width / 2 * std::abs(-s * ax + c * ay);
      }
      if (std::abs(dx * ax + dy * ay) > reach) return false;
    }
  return true;
}

bool FloorGrid::occupied(double x, double y) const {
  const int cx = int(std::floor((x - origin_x) / resolution)), cy = int(std::floor((y - origin_y) / resolution));
  if (cx < 0 || cy < 0 || cx >= width || cy >= height) return true;  // off the map
  return cells[size_t(cy) * width + cx] != 0;
}

void FloorGrid::prepare() {
  const float big = 1e9f, d1 = float(resolution), d2 = float(resolution * std::sqrt(2.0));
  clearance.assign(cells.size(), big);
  for (size_t i = 0; i < cells.size(); ++i)
    if (cells[i] != 0) clearance[i] = 0;
  auto at = [&](int x, int y) -> float& { return clearance[size_t(y) * width + x]; };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float& c = at(x, y);
      if (x > 0) c = std::min(c, at(x - 1, y) + d1);
      if (y > 0) c = std::min(c, at(x, y - 1) + d1);
      if (x > 0 && y > 0) c = std::min(c, at(x - 1, y - 1) + d2);
      if (x + 1 < width && y > 0) c = std::min(c, at(x + 1, y - 1) + d2);
    }
  for (int y = height - 1; y >= 0; --y)
    for (int x = width - 1; x >= 0; --x) {
      float& c = at(x, y);
      if (x + 1 < width) c = std::min(c, at(x + 1, y) + d1);
      if (y + 1 < height) c = std::min(c, at(x, y + 1) + d1);
      if (x + 1 < width && y + 1 < height) c = std::min(c, at(x + 1, y + 1) + d2);
      if (x > 0 && y + 1 < height) c = std::min(c, at(x - 1, y + 1) + d2);
    }
}

void FloorGrid::mark_rectangle(double x, double y, double yaw, double length, double wid) {
  // a cell is touched when its centre lies within the rectangle grown by half a cell's diagonal
  const double grow = resolution * std::sqrt(0.5), hl = length / 2 + grow, hw = wid / 2 + grow;
  const double c = std::cos(yaw), s = std::sin(yaw), reach = std::hypot(hl, hw);
  const int x0 = std::max(0, int(std::floor((x - reach - origin_x) / resolution)));
  const int x1 = std::min(width - 1, int(std::floor((x + reach - origin_x) / resolution)));
  const int y0 = std::max(0, int(std::floor((y - reach - origin_y) / resolution)));
  const int y1 = std::min(height - 1, int(std::floor((y + reach - origin_y) / resolution)));
  for (int cy = y0; cy <= y1; ++cy)
    for (int cx = x0; cx <= x1; ++cx) {
      const double dx = origin_x + (cx + 0.5) * resolution - x, dy = origin_y + (cy + 0.5) * resolution - y;
      if (std::abs(c * dx + s * dy) <= hl && std::abs(-s * dx + c * dy) <= hw) cells[size_t(cy) * width + cx] = 100;
    }
}

double FloorGrid::clearance_at(double x, double y) const {
  const int cx = int(std::floor((x - origin_x) / resolution)), cy = int(std::floor((y - origin_y) / resolution));
  if (cx < 0 || cy < 0 || cx >= width || cy >= height) return 0;
  return clearance[size_t(cy) * width + cx];
}

bool FloorGrid::footprint_free(double x, double y, double yaw, double length, double wid, double margin) const {
  const double hl = length / 2 + margin, hw = wid / 2 + margin;
  if (!clearance.empty()) {
    // off the map is occupied: only the distance transform's inside is trusted
    const double c = clearance_at(x, y);
    const double outer = std::hypot(hl, hw) + resolution;  // the whole footprint fits in this circle
    if (c > outer && x - outer > min_x() && y - outer > min_y() && x + outer < max_x() && y + outer < max_y())
      return true;
    if (c < std::min(hl, hw) - resolution) return false;  // something is inside it
  }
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
