// The blend an arm takes when no common speed factor exists: checked, over seeded random
// velocities and ranges, against a search of the whole unit square. A failure prints the seed.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "path_blend.hpp"

using namespace emu::robot;

namespace {
double blend_cost(const std::vector<double>& c, const std::vector<double>& w, double a, double b) {
  double s = 0;
  for (size_t i = 0; i < c.size(); ++i) s += std::pow(a * c[i] + b * w[i] - w[i], 2);
  return s;
}

bool within_ranges(const std::vector<double>& c, const std::vector<double>& w, const std::vector<VelocityRange>& r,
                   double a, double b, double slack) {
  for (size_t i = 0; i < c.size(); ++i) {
    const double u = a * c[i] + b * w[i];
    if (u < r[i].lower - slack || u > r[i].upper + slack) return false;
  }
  return true;
}
}  // namespace

TEST(PathBlend, PropertyTheBlendIsFeasibleAndNoPointOfTheSquareIsNearer) {
  std::mt19937 rng(11);
  int found = 0;
  for (int k = 0; k < 400; ++k) {
    const unsigned seed = rng();
    std::mt19937 r(seed);
    std::uniform_real_distribution<double> speed(-2, 2), width(0.05, 0.6);
    const size_t n = 2 + r() % 5;
    std::vector<double> current(n), wanted(n);
    std::vector<VelocityRange> ranges(n);
    for (size_t i = 0; i < n; ++i) {
      current[i] = speed(r);
      wanted[i] = speed(r);
      // a joint's range: about its current velocity, as its acceleration limit makes it
      const double centre = current[i] + 0.3 * speed(r), half = width(r);
      ranges[i] = {centre - half, centre + half};
    }
    Blend b{};
    const bool ok = nearest_feasible_blend(current, wanted, ranges, b);
    double grid_best = INFINITY;
    for (int i = 0; i <= 200; ++i)
      for (int j = 0; j <= 200; ++j) {
        const double a = i / 200.0, be = j / 200.0;
        if (within_ranges(current, wanted, ranges, a, be, 0))
          grid_best = std::min(grid_best, blend_cost(current, wanted, a, be));
      }
    if (std::isfinite(grid_best)) {
      ASSERT_TRUE(ok) << "seed " << seed << ": a feasible blend exists and none was found";
    }
    if (!ok) continue;
    ++found;
    EXPECT_GE(b.of_current, -1e-12) << "seed " << seed;
    EXPECT_LE(b.of_current, 1 + 1e-12) << "seed " << seed;
    EXPECT_GE(b.of_wanted, -1e-12) << "seed " << seed;
    EXPECT_LE(b.of_wanted, 1 + 1e-12) << "seed " << seed;
    ASSERT_TRUE(within_ranges(current, wanted, ranges, b.of_current, b.of_wanted, 1e-9))
        << "seed " << seed << ": the blend is outside a joint's range";
    ASSERT_LE(blend_cost(current, wanted, b.of_current, b.of_wanted), grid_best + 1e-9)
        << "seed " << seed << ": a point of the square is nearer the wanted velocity";
  }
  EXPECT_GT(found, 40);  // the instances are not all infeasible
}

TEST(PathBlend, AFeasibleWantedVelocityIsTakenWhole) {
  Blend b{};
  ASSERT_TRUE(nearest_feasible_blend({1, 0}, {0.5, 0.5}, {{0, 2}, {0, 2}}, b));
  EXPECT_DOUBLE_EQ(b.of_current, 0);
  EXPECT_DOUBLE_EQ(b.of_wanted, 1);
}

TEST(PathBlend, DegenerateCasesHaveAnAnswerWithinTheRanges) {
  Blend b{};
  // the velocity it has along the wanted one: the wanted one, when feasible
  ASSERT_TRUE(nearest_feasible_blend({1, 2}, {0.5, 1}, {{0, 0.6}, {0, 1.2}}, b));
  EXPECT_NEAR(b.of_current * 1 + b.of_wanted * 0.5, 0.5, 1e-12);
  // a range of one velocity (a joint braking as hard as it can)
  ASSERT_TRUE(nearest_feasible_blend({1, 1}, {0, 2}, {{0.9, 0.9}, {0, 3}}, b));
  EXPECT_NEAR(b.of_current, 0.9, 1e-12);
  // nothing moves and nothing is wanted
  ASSERT_TRUE(nearest_feasible_blend({0, 0}, {0, 0}, {{-1, 1}, {-1, 1}}, b));
  EXPECT_TRUE(std::isfinite(b.of_current) && std::isfinite(b.of_wanted));
}

TEST(PathBlend, NoBlendWithinTheRangesIsSaid) {
  Blend b{};
  // a joint that must move faster than either velocity could make it
  EXPECT_FALSE(nearest_feasible_blend({1, 0}, {0.5, 0.5}, {{0, 2}, {3, 4}}, b));
}
