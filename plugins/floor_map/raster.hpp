// The floor map's grid, without ROS: the static geometry that reaches into a height band,
// marked on a grid of cells (unit-tested as a property in test/unit/floor_map/).
#pragma once
#include <cstdint>
#include <vector>

#include "emulator/world.hpp"

namespace floor_map {

struct Grid {
  double x0 = 0, y0 = 0, resolution = 0.05;  // the corner of cell (0, 0), m per cell
  unsigned width = 0, height = 0;
  std::vector<std::int8_t> cells;   // row by row from y0; 100 occupied, 0 free (OccupancyGrid's values)
  std::size_t obstacle_shapes = 0;  // shapes that reach into the band
  bool occupied(unsigned x, unsigned y) const { return cells[std::size_t(y) * width + x] == 100; }
};

// The world-frame bounding box of a shape on an entity at `entity` (conservative when rotated).
void shape_bounds(const emu::Pose& entity, const emu::Shape& s, emu::Vec3& lo, emu::Vec3& hi);

// Every cell that a static (never moving), non-sensor shape's bounding box covers, for the shapes
// whose bounding box reaches into [band_lo, band_hi]: the floor below the band and what hangs
// above it are left out.
Grid rasterize(const emu::World& world, double xmin, double ymin, double xmax, double ymax, double resolution,
               double band_lo, double band_hi);

}  // namespace floor_map
