// The track of an overhead conveyor: named segments (polylines, corners rounded by arcs) joined
// end to start. A segment with two successors is a switch; a diverter picks the route.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "emulator/pose.hpp"

namespace pnf {

using emu::Pose;
using emu::Vec3;

class Segment {
 public:
  // `corner_radius` rounds every interior corner (and, when closed, the joint) with a tangent arc
  // of enough points that the chord error stays under 1 mm. Arc length s starts at the first
  // point; on a closed loop where the path comes nearest it (the middle of its corner if rounded).
  Segment(std::string name, std::vector<Vec3> points, bool closed, double corner_radius);
  const std::string& name() const { return name_; }
  double length() const { return cum_.back(); }
  bool closed() const { return closed_; }
  Vec3 position(double s) const;  // s clamped to [0, length]
  Vec3 tangent(double s) const;   // unit
  Pose pose(double s) const;      // x along the track, z up (as far as the slope allows)
  const Vec3& start() const { return pts_.front(); }
  const Vec3& end() const { return pts_.back(); }

 private:
  size_t span(double s) const;  // index i with cum_[i] <= s < cum_[i+1]
  std::string name_;
  bool closed_;
  std::vector<Vec3> pts_;
  std::vector<double> cum_;  // arc length at each point
};

struct TrackError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Network {
 public:
  int add(Segment s);  // returns its index
  // Joins `from`'s end to `to`'s start; they must meet within 1 mm.
  void connect(int from, int to);
  int find(const std::string& name) const;  // -1 if none
  const Segment& segment(int i) const { return segs_.at(i); }
  size_t size() const { return segs_.size(); }
  const std::vector<int>& next(int i) const { return next_.at(i); }
  // Every segment must lead somewhere (the track is closed as a whole).
  void validate() const;

 private:
  std::vector<Segment> segs_;
  std::vector<std::vector<int>> next_;
};

}  // namespace pnf
