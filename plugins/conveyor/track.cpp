#include "track.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pnf {
namespace {

// Replaces the corner at b (between a and c) by a tangent arc of radius r.
void round_corner(const Vec3& a, const Vec3& b, const Vec3& c, double r, std::vector<Vec3>& out) {
  const Vec3 u = (a - b).normalized(), v = (c - b).normalized();
  const double cosang = std::clamp(u.dot(v), -1.0, 1.0);
  const double ang = std::acos(cosang);  // between the two legs
  if (r <= 0 || ang > M_PI - 1e-6 || ang < 1e-6) {
    out.push_back(b);
    return;
  }
  double t = r / std::tan(ang / 2);  // distance from b to the tangent points
  t = std::min({t, 0.49 * (a - b).norm(), 0.49 * (c - b).norm()});
  const double rr = t * std::tan(ang / 2);
  const Vec3 p0 = b + u * t, p1 = b + v * t;
  const Vec3 bis = (u + v).normalized();
  const Vec3 centre = b + bis * std::sqrt(rr * rr + t * t);
  const double sweep = M_PI - ang;
  // chord error r (1 - cos(dphi / 2)) <= 1 mm
  const double dphi = 2 * std::acos(std::max(0.0, 1 - 0.001 / std::max(rr, 1e-6)));
  const int n = std::max(2, int(std::ceil(sweep / std::max(dphi, 1e-3))));
  const Vec3 e0 = (p0 - centre).normalized(), e1 = (p1 - centre).normalized();
  for (int i = 0; i <= n; ++i) {
    const double f = double(i) / n;
    // spherical interpolation between the two radii
    const double om = std::acos(std::clamp(e0.dot(e1), -1.0, 1.0));
    Vec3 d = om < 1e-9 ? e0 : (std::sin((1 - f) * om) * e0 + std::sin(f * om) * e1) / std::sin(om);
    out.push_back(centre + rr * d);
  }
}

// The closed polyline `ring` (its last point joins its first) as a path from the point on it
// nearest `origin` once round to that point again.
std::vector<Vec3> start_nearest(const std::vector<Vec3>& ring, const Vec3& origin) {
  const size_t m = ring.size();
  size_t best_edge = 0;
  Vec3 best = ring[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < m; ++k) {
    const Vec3 &a = ring[k], &b = ring[(k + 1) % m];
    const Vec3 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double f = len2 > 0 ? std::clamp((origin - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vec3 p = a + f * ab;
    const double d = (p - origin).norm();
    if (d < best_d - 1e-12) best_d = d, best = p, best_edge = k;
  }
  std::vector<Vec3> path{best};
  for (size_t j = 1; j <= m; ++j) path.push_back(ring[(best_edge + j) % m]);
  path.push_back(best);
  return path;
}

}  // namespace

Segment::Segment(std::string name, std::vector<Vec3> points, bool closed, double r)
    : name_(std::move(name)), closed_(closed) {
  if (points.size() < 2) throw TrackError("segment '" + name_ + "': needs at least 2 points");
  if (closed && points.size() < 3) throw TrackError("segment '" + name_ + "': a closed loop needs at least 3 points");
  for (size_t i = 0; i + 1 < points.size(); ++i)
    if ((points[i + 1] - points[i]).norm() < 1e-6)
      throw TrackError("segment '" + name_ + "': points " + std::to_string(i) + " and " + std::to_string(i + 1) +
                       " coincide");
  if (closed && (points.front() - points.back()).norm() < 1e-6) points.pop_back();  // written closed already
  const size_t n = points.size();
  if (closed) {
    // Rounded from the middle of the first leg so that every corner, the joint included, is an
    // arc; then turned so that s = 0 is where the path comes nearest the first point (the point
    // itself, or the middle of its rounded corner): a user places stops from the first point.
    std::vector<Vec3> ring{(points[0] + points[1]) / 2};
    for (size_t i = 1; i <= n; ++i) round_corner(points[i - 1], points[i % n], points[(i + 1) % n], r, ring);
    pts_ = start_nearest(ring, points[0]);
  } else {
    pts_.push_back(points.front());
    for (size_t i = 1; i + 1 < n; ++i) round_corner(points[i - 1], points[i], points[i + 1], r, pts_);
    pts_.push_back(points.back());
  }
  // drop repeats the rounding may have made
  std::vector<Vec3> clean{pts_.front()};
  for (size_t i = 1; i < pts_.size(); ++i)
    if ((pts_[i] - clean.back()).norm() > 1e-9) clean.push_back(pts_[i]);
  pts_ = clean;
  cum_.assign(1, 0.0);
  for (size_t i = 1; i < pts_.size(); ++i) cum_.push_back(cum_.back() + (pts_[i] - pts_[i - 1]).norm());
}

size_t Segment::span(double s) const {
  auto it = std::upper_bound(cum_.begin(), cum_.end(), s);
  size_t i = it == cum_.begin() ? 0 : size_t(it - cum_.begin()) - 1;
  return std::min(i, pts_.size() - 2);
}

Vec3 Segment::position(double s) const {
  s = std::clamp(s, 0.0, length());
  const size_t i = span(s);
  const double f = (s - cum_[i]) / (cum_[i + 1] - cum_[i]);
  return pts_[i] + f * (pts_[i + 1] - pts_[i]);
}

Vec3 Segment::tangent(double s) const {
  const size_t i = span(std::clamp(s, 0.0, length()));
  return (pts_[i + 1] - pts_[i]).normalized();
}

Pose Segment::pose(double s) const {
  const Vec3 x = tangent(s);
  Vec3 y = Vec3::UnitZ().cross(x);
  if (y.norm() < 1e-9) y = Vec3::UnitY();  // a vertical leg
  y.normalize();
  const Vec3 z = x.cross(y);
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return Pose(position(s), emu::Quat(m).normalized());
}

int Network::add(Segment s) {
  if (find(s.name()) >= 0) throw TrackError("segment '" + s.name() + "' is defined twice");
  segs_.push_back(std::move(s));
  next_.emplace_back();
  return int(segs_.size()) - 1;
}

void Network::connect(int from, int to) {
  const Segment &a = segs_.at(from), &b = segs_.at(to);
  const double gap = (a.end() - b.start()).norm();
  if (gap > 0.001)
    throw TrackError("segment '" + a.name() + "' ends " + std::to_string(gap) + " m away from the start of '" +
                     b.name() + "': a successor must start where its predecessor ends");
  if (next_[from].size() >= 2) throw TrackError("segment '" + a.name() + "': at most two successors (a switch)");
  next_[from].push_back(to);
}

int Network::find(const std::string& name) const {
  for (size_t i = 0; i < segs_.size(); ++i)
    if (segs_[i].name() == name) return int(i);
  return -1;
}

void Network::validate() const {
  if (segs_.empty()) throw TrackError("the track has no segments");
  for (size_t i = 0; i < segs_.size(); ++i)
    if (next_[i].empty())
      throw TrackError("segment '" + segs_[i].name() + "' leads nowhere: give it a next (the track must be closed)");
}

}  // namespace pnf
