#include "raster.hpp"

#include <algorithm>
#include <cmath>

namespace floor_map {

using emu::Shape;
using emu::Vec3;

void shape_bounds(const emu::Pose& entity, const Shape& s, Vec3& lo, Vec3& hi) {
  Vec3 half = Vec3::Zero();
  switch (s.kind) {
    case Shape::Kind::Box:
      half = s.size / 2;
      break;
    case Shape::Kind::Sphere:
      half = Vec3::Constant(s.radius);
      break;
    case Shape::Kind::Cylinder:
      half = Vec3(s.radius, s.radius, s.length / 2);
      break;
    case Shape::Kind::Capsule:
      half = Vec3(s.radius, s.radius, s.length / 2 + s.radius);
      break;
    case Shape::Kind::Mesh: {
      Vec3 a, b;
      s.mesh->bounds(a, b);
      half = (b - a).cwiseAbs() / 2 + (a + b).cwiseAbs() / 2;
      break;
    }
  }
  const emu::Pose w = entity * s.offset;
  const Eigen::Matrix3d r = w.q.toRotationMatrix().cwiseAbs();
  const Vec3 e = r * half;
  lo = w.p - e;
  hi = w.p + e;
}

Grid rasterize(const emu::World& world, double xmin, double ymin, double xmax, double ymax, double res, double band_lo,
               double band_hi) {
  Grid g;
  g.x0 = xmin;
  g.y0 = ymin;
  g.resolution = res;
  g.width = unsigned(std::ceil((xmax - xmin) / res));
  g.height = unsigned(std::ceil((ymax - ymin) / res));
  g.cells.assign(std::size_t(g.width) * g.height, 0);
  world.for_each([&](const emu::Entity& e) {
    if (!e.static_chain || e.spec.sensor) return;  // what never moves is the map
    for (const Shape& s : e.spec.shapes) {
      Vec3 lo, hi;
      shape_bounds(e.world, s, lo, hi);
      if (hi.z() < band_lo || lo.z() > band_hi) continue;  // the floor, or overhead
      ++g.obstacle_shapes;
      const int x0 = std::max(0, int(std::floor((lo.x() - xmin) / res))),
                x1 = std::min(int(g.width) - 1, int(std::floor((hi.x() - xmin) / res)));
      const int y0 = std::max(0, int(std::floor((lo.y() - ymin) / res))),
                y1 = std::min(int(g.height) - 1, int(std::floor((hi.y() - ymin) / res)));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) g.cells[std::size_t(y) * g.width + x] = 100;
    }
  });
  return g;
}

}  // namespace floor_map
