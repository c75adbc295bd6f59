// A laser scanner's sweep against geometry whose answer is known: a wall at a distance and an
// angle, a post, beams past an edge, what it ignores, the range limits, and seeded noise.
#include <gtest/gtest.h>

#include <cmath>

#include "emulator/world.hpp"
#include "scan.hpp"

using namespace emu;
using laser_scanner::ScanSpec;
using laser_scanner::sweep;

namespace {

EntitySpec solid(const std::string& name, const Shape& s, const Pose& pose, const std::string& parent = "") {
  EntitySpec e;
  e.name = name;
  e.shapes.push_back(s);
  e.pose = pose;
  e.parent = parent;
  return e;
}
Pose at(double x, double y, double z, double yaw = 0) {
  return Pose(Vec3(x, y, z), Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())));
}
bool none(EntityId) { return false; }
double beam_angle(const ScanSpec& s, int i) { return s.angle_min() + i * s.angle_increment(); }

}  // namespace

TEST(LaserSweep, AWallAtAKnownDistanceAndAngle) {
  // a wall whose face is 3 m ahead along a line turned 30 degrees from the scanner's x
  SteppedWorld w;
  const double yaw = 30 * M_PI / 180;
  w.add(solid("wall", Shape::box(Vec3(0.2, 40, 2)),
              Pose(Vec3(3.1 * std::cos(yaw), 3.1 * std::sin(yaw), 0.5), Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())))));
  ScanSpec s;
  s.fov = M_PI;
  s.beams = 181;
  std::mt19937_64 rng(1);
  const auto r = sweep(w, at(0, 0, 0.5), s, none, rng);
  ASSERT_EQ(r.size(), 181u);
  for (int i = 0; i < s.beams; ++i) {
    const double off = beam_angle(s, i) - yaw;  // the beam's angle from the wall's normal
    if (std::abs(off) < 80 * M_PI / 180) {
      EXPECT_NEAR(r[i], 3.0 / std::cos(off), 1e-4 * (1 + 3.0 / std::cos(off))) << "beam " << i;
    }
  }
  EXPECT_NEAR(r[120], 3.0, 1e-4);  // the beam along the normal: +30 degrees is beam 90 + 30
}

TEST(LaserSweep, APostAndBeamsPastItsEdgesReturnNothing) {
  SteppedWorld w;
  const double radius = 0.5;
  w.add(solid("post", Shape::cylinder(radius, 3), at(4, 0, 1)));
  ScanSpec s;
  s.fov = 0.6;
  s.beams = 61;  // 0.01 rad apart
  std::mt19937_64 rng(1);
  const auto r = sweep(w, at(0, 0, 0.5), s, none, rng);
  // the ray mirror's cylinder is a 32-gon: a face lies up to r (1 - cos(pi/32)) inside the
  // circle, which a beam meeting it at incidence i sees as that over cos i
  const double sag = radius * (1 - std::cos(M_PI / 32));
  int hits = 0;
  for (int i = 0; i < s.beams; ++i) {
    const double a = beam_angle(s, i);
    const double miss = 4 * std::sin(std::abs(a));  // the beam's distance from the post's axis
    if (miss < radius - 0.02) {
      // the circle's near crossing of the ray: 4 cos a - sqrt(r^2 - d^2)
      const double cos_incidence = std::sqrt(1 - (miss / radius) * (miss / radius));
      EXPECT_NEAR(r[i], 4 * std::cos(a) - std::sqrt(radius * radius - miss * miss), sag / cos_incidence + 1e-4)
          << "beam " << i;
      ++hits;
    } else if (miss > radius + 0.02) {
      EXPECT_TRUE(std::isinf(r[i]) && r[i] > 0) << "beam " << i << " past the edge: " << r[i];
    }
  }
  EXPECT_GT(hits, 10);
}

TEST(LaserSweep, ItSeesThroughItsVehicleAndWhatItIgnores) {
  SteppedWorld w;
  const EntityId agv = w.add(solid("agv", Shape::box(Vec3(1, 0.6, 0.3)), at(0, 0, 0.15)));
  const EntityId load = w.add(solid("load", Shape::box(Vec3(0.3, 0.3, 0.3)), at(0.2, 0, 0.2), "agv"));
  w.add(solid("wall", Shape::box(Vec3(0.2, 10, 2)), at(5.1, 0, 1)));
  ScanSpec s;
  s.fov = 0.2;
  s.beams = 3;
  std::mt19937_64 rng(1);
  // the scanner sits inside its vehicle's box, behind the load, as a real one does in a cut-out
  const Pose scanner = at(-0.2, 0, 0.2);
  const auto blind = sweep(w, scanner, s, none, rng);
  EXPECT_LT(blind[1], 1.0);  // it sees its own load (or vehicle) first
  const auto seen = sweep(
      w, scanner, s, [&](EntityId id) { return id == agv || id == load; }, rng);
  EXPECT_NEAR(seen[1], 5.2, 1e-3);  // the wall's face at x = 5, from x = -0.2
}

TEST(LaserSweep, RangesBeyondTheLimitsFollowRep117) {
  SteppedWorld w;
  w.add(solid("near", Shape::box(Vec3(0.02, 10, 2)), at(0.03, 0, 0.5)));  // face at 0.02 m
  w.add(solid("far", Shape::box(Vec3(0.2, 10, 2)), at(-30.1, 0, 0.5)));   // 30 m behind
  ScanSpec s;
  s.fov = 2 * M_PI * 0.999;
  s.beams = 3;  // about -180, 0 and +180 degrees
  s.range_min = 0.05;
  s.range_max = 20;
  std::mt19937_64 rng(1);
  const auto r = sweep(w, at(0, 0, 0.5), s, none, rng);
  EXPECT_TRUE(std::isinf(r[1]) && r[1] < 0) << r[1];  // closer than range_min: -inf
  EXPECT_TRUE(std::isinf(r[0]) && r[0] > 0) << r[0];  // beyond range_max: +inf
}

TEST(LaserSweep, NoiseAndDropoutsAreSeededAndOfTheirSize) {
  // property: over seeds, the noise has the asked sigma and mean 0, the dropouts their share,
  // and one seed gives one scan
  SteppedWorld w;
  w.add(solid("wall", Shape::box(Vec3(0.2, 400, 2)), at(2.1, 0, 0.5)));
  ScanSpec s;
  s.fov = 0.5;
  s.beams = 2001;
  s.noise_sigma = 0.01;
  s.dropout = 0.1;
  for (unsigned seed = 0; seed < 10; ++seed) {
    std::mt19937_64 a(seed), b(seed);
    const auto r = sweep(w, at(0, 0, 0.5), s, none, a);
    EXPECT_EQ(r, sweep(w, at(0, 0, 0.5), s, none, b)) << "seed " << seed;
    double sum = 0, sq = 0;
    int returns = 0;
    for (int i = 0; i < s.beams; ++i) {
      if (std::isinf(r[i])) continue;
      const double e = r[i] - 2.0 / std::cos(beam_angle(s, i));
      sum += e, sq += e * e, ++returns;
    }
    const double dropped = 1.0 - double(returns) / s.beams;
    EXPECT_NEAR(dropped, 0.1, 0.03) << "seed " << seed;
    EXPECT_NEAR(sum / returns, 0.0, 0.0015) << "seed " << seed;
    EXPECT_NEAR(std::sqrt(sq / returns), 0.01, 0.0015) << "seed " << seed;
  }
}
