// Track geometry: arc length, position at a distance, rounded corners, wrap-around, switches.
#include <gtest/gtest.h>

#include "track.hpp"

using namespace pnf;

TEST(Track, PolylineArcLengthAndPositions) {
  Segment s("a", {Vec3(0, 0, 3), Vec3(4, 0, 3), Vec3(4, 3, 3)}, false, 0.0);
  EXPECT_DOUBLE_EQ(s.length(), 7.0);
  EXPECT_NEAR((s.position(2.0) - Vec3(2, 0, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.position(5.0) - Vec3(4, 1, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.position(99) - Vec3(4, 3, 3)).norm(), 0, 1e-12);  // clamped
  EXPECT_NEAR((s.tangent(5.0) - Vec3(0, 1, 0)).norm(), 0, 1e-12);
  // the pose's x runs along the track and z stays up
  Pose p = s.pose(5.0);
  EXPECT_NEAR((p.q * Vec3::UnitX() - Vec3::UnitY()).norm(), 0, 1e-9);
  EXPECT_NEAR((p.q * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 0, 1e-9);
}

TEST(Track, RoundedCornersFollowTheArc) {
  const double r = 1.0;
  Segment s("a", {Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 4, 0)}, false, r);
  // straight 3, quarter arc pi/2 * r, straight 3
  EXPECT_NEAR(s.length(), 3 + M_PI / 2 * r + 3, 0.002);
  // every point of the arc is r from the centre (3, 1)
  for (double d = 3.0; d <= 3 + M_PI / 2; d += 0.05) EXPECT_NEAR((s.position(d) - Vec3(3, 1, 0)).norm(), r, 0.0011);
}

TEST(Track, ClosedLoopWrapsAround) {
  Segment loop("loop", {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 4, 0), Vec3(0, 4, 0)}, true, 0.5);
  const double corner = 4 * (2 * 0.5) - 4 * (M_PI / 2 * 0.5);  // what rounding takes off the perimeter
  EXPECT_NEAR(loop.length(), 28 - corner, 0.004);
  EXPECT_NEAR((loop.start() - loop.end()).norm(), 0, 1e-12);  // ends where it starts
  Network net;
  int i = net.add(loop);
  net.connect(i, i);
  EXPECT_NO_THROW(net.validate());
}

// Issue 15, item 2: s = 0 at the first point a user wrote, not in the middle of the first leg.
TEST(Track, ClosedLoopStartsAtItsFirstPoint) {
  // sharp corners: the first point itself, and s runs along the first leg
  Segment sharp("loop", {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 4, 0), Vec3(0, 4, 0)}, true, 0);
  EXPECT_NEAR((sharp.start() - Vec3(0, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((sharp.position(3) - Vec3(3, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(sharp.length(), 28, 1e-12);
  // a rounded first corner: the middle of its arc, and d m along the first leg is s = d - r (1 - pi/4)
  const double r = 0.5;
  Segment round("loop", {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 4, 0), Vec3(0, 4, 0)}, true, r);
  const double arc_middle = r - r / std::sqrt(2.0);  // its distance from each leg
  EXPECT_NEAR((round.start() - Vec3(arc_middle, arc_middle, 0)).norm(), 0, 0.002);
  for (double d : {0.5, 3.0, 9.0})
    EXPECT_NEAR((round.position(d - r * (1 - M_PI / 4)) - Vec3(d, 0, 0)).norm(), 0, 0.002) << d;
  EXPECT_NEAR((round.start() - round.end()).norm(), 0, 1e-12);
  // a first point in the middle of a leg: exactly there, the loop's shape unchanged
  Segment mid("loop", {Vec3(5, 0, 0), Vec3(10, 0, 0), Vec3(10, 4, 0), Vec3(0, 4, 0), Vec3(0, 0, 0)}, true, r);
  EXPECT_NEAR((mid.start() - Vec3(5, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(mid.length(), round.length(), 1e-9);
  EXPECT_NEAR((mid.position(2) - Vec3(7, 0, 0)).norm(), 0, 1e-12);
  // the direction of the points is kept: s grows towards the second point
  EXPECT_GT(round.tangent(1.0).x(), 0.99);
}

TEST(Track, SwitchesAndErrors) {
  Network net;
  int a = net.add(Segment("a", {Vec3(0, 0, 0), Vec3(5, 0, 0)}, false, 0));
  int b =
      net.add(Segment("b", {Vec3(5, 0, 0), Vec3(10, 0, 0), Vec3(10, 5, 0), Vec3(0, 5, 0), Vec3(0, 0, 0)}, false, 0));
  int c = net.add(Segment("c", {Vec3(5, 0, 0), Vec3(5, 2, 0), Vec3(0, 2, 0), Vec3(0, 0, 0)}, false, 0));
  net.connect(a, b);
  net.connect(a, c);
  EXPECT_THROW(net.validate(), TrackError);  // b and c lead nowhere yet
  net.connect(b, a);
  net.connect(c, a);
  EXPECT_NO_THROW(net.validate());
  EXPECT_EQ(net.next(a).size(), 2u);
  EXPECT_THROW(net.connect(a, a), TrackError);  // a does not end where a starts
  try {
    net.add(Segment("d", {Vec3(0, 0, 0), Vec3(0, 0, 0)}, false, 0));
    FAIL();
  } catch (const TrackError& e) {
    EXPECT_EQ(std::string(e.what()), "segment 'd': points 0 and 1 coincide");
  }
  EXPECT_THROW(net.add(Segment("a", {Vec3(0, 0, 0), Vec3(1, 0, 0)}, false, 0)), TrackError);  // twice
}
