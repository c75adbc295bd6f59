#include "path_blend.hpp"

#include <cmath>
#include <limits>

namespace emu::robot {
namespace {

struct Point {
  double a, b;  // alpha, beta
};

// The part of the convex polygon where c0 * a + c1 * b <= limit, into `kept` (Sutherland-Hodgman,
// one edge).
void clip(const std::vector<Point>& polygon, double c0, double c1, double limit, std::vector<Point>& kept) {
  kept.clear();
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Point& p = polygon[i];
    const Point& q = polygon[(i + 1) % n];
    const double fp = c0 * p.a + c1 * p.b - limit, fq = c0 * q.a + c1 * q.b - limit;
    if (fp <= 0) kept.push_back(p);
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
      const double t = fp / (fp - fq);
      kept.push_back({p.a + t * (q.a - p.a), p.b + t * (q.b - p.b)});
    }
  }
}

}  // namespace

bool nearest_feasible_blend(const std::vector<double>& current, const std::vector<double>& wanted,
                            const std::vector<VelocityRange>& ranges, Blend& out) {
  // The blends within every joint's range: the unit square cut by two half-planes per joint.
  // Two buffers kept between calls, the polygon clipped from one into the other: a hundred arms
  // whose streams come here paid 2 n allocations each time (perf: nearly 3 % of their frame).
  static thread_local std::vector<Point> polygon, clipped;
  polygon.assign({{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  for (size_t i = 0; i < ranges.size() && !polygon.empty(); ++i) {
    clip(polygon, current[i], wanted[i], ranges[i].upper, clipped);
    clip(clipped, -current[i], -wanted[i], -ranges[i].lower, polygon);
  }
  if (polygon.empty()) return false;
  // |a c + b w - w|^2 = a^2 cc + 2 a (b - 1) cw + (b - 1)^2 ww: convex, and least (0) at the
  // square's corner (0, 1), or along a line through it when c is along w. So its least over the
  // polygon is on the polygon's boundary, a vertex or within an edge: every edge is searched
  // (4 + 2 n vertices at most), each in closed form.
  double cc = 0, cw = 0, ww = 0;
  for (size_t i = 0; i < current.size(); ++i) {
    cc += current[i] * current[i];
    cw += current[i] * wanted[i];
    ww += wanted[i] * wanted[i];
  }
  auto cost = [&](const Point& p) { return p.a * p.a * cc + 2 * p.a * (p.b - 1) * cw + (p.b - 1) * (p.b - 1) * ww; };
  Point best = polygon[0];
  double best_cost = std::numeric_limits<double>::infinity();
  auto consider = [&](const Point& p) {
    const double c = cost(p);
    // ties (a degenerate cost: current along wanted) go to the most progress towards the target
    if (c < best_cost - 1e-15 || (c <= best_cost + 1e-15 && p.b > best.b)) best = p, best_cost = c;
  };
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Point& p = polygon[i];
    const Point& q = polygon[(i + 1) % n];
    consider(p);
    // along p + t (q - p): the cost's derivative in t is zero at t = -g / h
    const double da = q.a - p.a, db = q.b - p.b;
    const double h = da * da * cc + 2 * da * db * cw + db * db * ww;
    const double g = p.a * da * cc + (da * (p.b - 1) + p.a * db) * cw + (p.b - 1) * db * ww;
    if (h > 0) {
      const double t = -g / h;
      if (t > 0 && t < 1) consider({p.a + t * da, p.b + t * db});
    }
  }
  out = {best.a, best.b};
  return true;
}

}  // namespace emu::robot
