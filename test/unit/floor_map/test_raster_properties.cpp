// The floor map's grid as a property: over seeded random floors (boxes of random size, yaw and
// height, static or not, in and out of the height band; random resolutions and bounds):
//  - no obstacle is missed: every cell whose centre lies in the footprint of a static box that
//    reaches into the band is occupied;
//  - nothing is invented: every occupied cell touches the bounding box of such a box;
//  - so the floor below the band, what hangs above it, moving bodies and sensors leave no mark.
// A failure prints the seed.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "raster.hpp"

using namespace emu;

namespace {

struct Box {
  Vec3 centre, size;
  double yaw;
  BodyType body;
  bool sensor;
};

bool marks(const Box& b, double band_lo, double band_hi) {
  return b.body == BodyType::Static && !b.sensor && b.centre.z() + b.size.z() / 2 >= band_lo &&
         b.centre.z() - b.size.z() / 2 <= band_hi;
}

// (x, y) inside the box's rotated footprint, by `margin` m at least
bool inside(const Box& b, double x, double y, double margin) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const double dx = x - b.centre.x(), dy = y - b.centre.y();
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  return std::abs(u) <= b.size.x() / 2 - margin && std::abs(v) <= b.size.y() / 2 - margin;
}

// the square cell [x, x + r] x [y, y + r] touches the box's axis-aligned bounding box
bool touches_bounds(const Box& b, double x, double y, double r) {
  const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
  const double hx = (c * b.size.x() + s * b.size.y()) / 2 + 1e-9, hy = (s * b.size.x() + c * b.size.y()) / 2 + 1e-9;
  return x <= b.centre.x() + hx && x + r >= b.centre.x() - hx && y <= b.centre.y() + hy && y + r >= b.centre.y() - hy;
}

}  // namespace

TEST(FloorMapProperty, NoObstacleMissedNothingInvented) {
  std::mt19937 seeds(19);
  for (int k = 0; k < 40; ++k) {
    const unsigned seed = seeds();
    std::mt19937 r(seed);
    auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(r); };
    const double res = uniform(0.02, 0.2), band_lo = 0.02, band_hi = uniform(0.5, 2.5);
    const double xmin = uniform(-6, -2), ymin = uniform(-6, -2), xmax = uniform(2, 6), ymax = uniform(2, 6);
    SCOPED_TRACE("seed " + std::to_string(seed) + ", resolution " + std::to_string(res));
    SteppedWorld w;
    std::vector<Box> boxes;
    EntitySpec floor;
    floor.name = "floor";
    floor.shapes.push_back(Shape::box(Vec3(20, 20, 0.1)));
    floor.pose = Pose(Vec3(0, 0, -0.05), Quat::Identity());
    w.add(floor);
    const int n = 1 + int(r() % 8);
    for (int i = 0; i < n; ++i) {
      Box b;
      b.size = Vec3(uniform(0.05, 1.5), uniform(0.05, 1.5), uniform(0.05, 1.0));
      const double z = r() % 4 == 0 ? uniform(band_hi + 0.6, band_hi + 2) : uniform(0, 1);  // some overhead
      b.centre = Vec3(uniform(-7, 7), uniform(-7, 7), z);
      b.yaw = r() % 2 ? uniform(-M_PI, M_PI) : 0.0;
      const unsigned kind = r() % 6;
      b.body = kind == 0 ? BodyType::Kinematic : kind == 1 ? BodyType::Dynamic : BodyType::Static;
      b.sensor = kind == 2;
      EntitySpec e;
      e.name = "box" + std::to_string(i);
      e.body = b.body;
      e.sensor = b.sensor;
      e.shapes.push_back(Shape::box(b.size));
      e.pose = Pose(b.centre, Quat(Eigen::AngleAxisd(b.yaw, Vec3::UnitZ())));
      w.add(e);
      boxes.push_back(b);
    }
    const floor_map::Grid g = floor_map::rasterize(w, xmin, ymin, xmax, ymax, res, band_lo, band_hi);
    ASSERT_EQ(g.width, unsigned(std::ceil((xmax - xmin) / res)));
    ASSERT_EQ(g.height, unsigned(std::ceil((ymax - ymin) / res)));
    for (unsigned y = 0; y < g.height; ++y)
      for (unsigned x = 0; x < g.width; ++x) {
        const double cx = xmin + (x + 0.5) * res, cy = ymin + (y + 0.5) * res;
        bool must = false, may = false;
        for (const Box& b : boxes) {
          if (!marks(b, band_lo, band_hi)) continue;
          must = must || inside(b, cx, cy, 1e-9);
          may = may || touches_bounds(b, xmin + x * res, ymin + y * res, res);
        }
        if (must) ASSERT_TRUE(g.occupied(x, y)) << "cell " << x << ", " << y << " lies in an obstacle";
        if (!may) ASSERT_FALSE(g.occupied(x, y)) << "cell " << x << ", " << y << " is marked with nothing there";
      }
  }
}
