// Ray casts through the Embree mirror, against geometry whose answer is known.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "emulator/world.hpp"

#include "scene_text.hpp"

using namespace emu;
using emu::testing::at;

namespace {
EntitySpec shape_entity(const std::string& name, const Shape& s, const Pose& pose, BodyType body = BodyType::Static) {
  EntitySpec e;
  e.name = name;
  e.shapes.push_back(s);
  e.pose = pose;
  e.body = body;
  return e;
}
}  // namespace

TEST(Rays, HitBoxSphereCylinderAtKnownDistances) {
  SteppedWorld w;
  EntityId b = w.add(shape_entity("box", Shape::box(Vec3(2, 2, 2)), at(10, 0, 0)));
  EntityId s = w.add(shape_entity("ball", Shape::sphere(0.5), at(0, 10, 0)));
  EntityId c = w.add(shape_entity("post", Shape::cylinder(0.5, 4), at(0, -10, 0)));
  auto hb = w.raycast(Vec3::Zero(), Vec3(1, 0, 0), 100);
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->entity, b);
  EXPECT_NEAR(hb->distance, 9.0, 1e-5);
  EXPECT_NEAR((hb->normal - Vec3(-1, 0, 0)).norm(), 0, 1e-5);
  auto hs = w.raycast(Vec3::Zero(), Vec3(0, 2, 0), 100);  // direction need not be unit
  ASSERT_TRUE(hs);
  EXPECT_EQ(hs->entity, s);
  EXPECT_NEAR(hs->distance, 9.5, 1e-5);  // spheres are exact
  auto hc = w.raycast(Vec3::Zero(), Vec3(0, -1, 0), 100);
  ASSERT_TRUE(hc);
  EXPECT_EQ(hc->entity, c);
  EXPECT_NEAR(hc->distance, 9.5, 0.5 * (1 - std::cos(M_PI / 32)) + 1e-5);  // 32-gon
  EXPECT_FALSE(w.raycast(Vec3::Zero(), Vec3(0, 0, 1), 100));
  EXPECT_FALSE(w.raycast(Vec3::Zero(), Vec3(1, 0, 0), 5));  // beyond max distance
  EXPECT_FALSE(w.raycast(Vec3::Zero(), Vec3(0, 0, 0), 5));  // no direction
}

TEST(Rays, RotatedAndMovedEntitiesAndIgnore) {
  SteppedWorld w;
  // a plate rotated 90 degrees about y stands up as a wall at x = 3
  EntityId wall =
      w.add(shape_entity("wall", Shape::box(Vec3(4, 4, 0.2)), Pose::from_xyz_rpy(Vec3(3, 0, 0), Vec3(0, M_PI / 2, 0))));
  EntityId cart = w.add(shape_entity("cart", Shape::box(Vec3(0.2, 0.2, 0.2)), at(1, 0, 0), BodyType::Kinematic));
  auto h = w.raycast(Vec3::Zero(), Vec3(1, 0, 0), 100);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->entity, cart);
  EXPECT_NEAR(h->distance, 0.9, 1e-5);
  h = w.raycast(Vec3::Zero(), Vec3(1, 0, 0), 100, cart);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->entity, wall);
  EXPECT_NEAR(h->distance, 2.9, 1e-5);
  EXPECT_NEAR(std::abs(h->normal.x()), 1, 1e-5);
  w.set_local_pose(cart, at(0, 5, 0));  // out of the way: the mirror follows
  h = w.raycast(Vec3::Zero(), Vec3(1, 0, 0), 100);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->entity, wall);
  w.remove(wall);
  EXPECT_FALSE(w.raycast(Vec3::Zero(), Vec3(1, 0, 0), 100));
}

TEST(Rays, BatchMatchesSingleAndSkipsSensors) {
  SteppedWorld w;
  w.add(shape_entity("floor", Shape::box(Vec3(10, 10, 0.1)), at(0, 0, -0.05)));
  EntitySpec sensor = shape_entity("gate", Shape::box(Vec3(1, 1, 1)), at(0, 0, 1));
  sensor.sensor = true;
  w.add(sensor);
  std::vector<Vec3> o, d;
  for (int i = 0; i < 50; ++i) {
    o.push_back(Vec3(-2 + 0.08 * i, 0.3, 2));
    d.push_back(Vec3(0.01 * i, 0, -1));
  }
  auto hits = w.raycast_batch(o, d, 10);
  ASSERT_EQ(hits.size(), o.size());
  for (size_t i = 0; i < o.size(); ++i) {
    auto single = w.raycast(o[i], d[i], 10);
    ASSERT_EQ(bool(hits[i]), bool(single));
    ASSERT_TRUE(single);
    EXPECT_EQ(w.get(single->entity)->name(), "floor");  // the sensor volume is invisible
    EXPECT_NEAR(hits[i]->distance, single->distance, 1e-9);
    EXPECT_NEAR(single->point.z(), 0, 1e-5);
  }
}

namespace {
struct Box {
  EntityId id;
  Vec3 centre, half;
};

// The slab method: where the ray enters the box, and how far that point is from the edges of
// the face it enters by (a ray that close to an edge may go either way in float arithmetic).
// A ray from inside a box counts as a close call (margin 0): it meets the box from within.
bool enters(const Box& b, const Vec3& o, const Vec3& d, double& t, double& margin) {
  double t0 = 0, t1 = 1e9;
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    const double lo = (b.centre[k] - b.half[k] - o[k]) / d[k], hi = (b.centre[k] + b.half[k] - o[k]) / d[k];
    const double near = std::min(lo, hi), far = std::max(lo, hi);
    if (near > t0) t0 = near, axis = k;
    t1 = std::min(t1, far);
  }
  if (t0 > t1) return false;
  if (axis < 0) {  // the origin is inside
    t = 0, margin = 0;
    return true;
  }
  t = t0;
  margin = 1e9;
  const Vec3 p = o + d * t;
  for (int k = 0; k < 3; ++k)
    if (k != axis) margin = std::min(margin, b.half[k] - std::abs(p[k] - b.centre[k]));
  return true;
}
}  // namespace

TEST(Rays, PassingOverSkippedEntitiesFindsTheFirstOneNotSkipped) {
  int checked = 0;
  for (unsigned seed = 0; seed < 30; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    SteppedWorld w;
    std::vector<Box> boxes;
    for (int k = 0; k < 12; ++k) {  // they may overlap: a skipped box inside another one too
      const Vec3 c(4 * u(rng), 4 * u(rng), 4 * u(rng)),
          half(0.2 + 0.5 * std::abs(u(rng)), 0.2 + 0.5 * std::abs(u(rng)), 0.2 + 0.5 * std::abs(u(rng)));
      const BodyType body = k % 2 ? BodyType::Kinematic : BodyType::Static;
      boxes.push_back(
          {w.add(shape_entity("box_" + std::to_string(k), Shape::box(2 * half), at(c.x(), c.y(), c.z()), body)), c,
           half});
    }
    std::set<EntityId> skipped;
    for (const Box& b : boxes)
      if (u(rng) > 0) skipped.insert(b.id);
    const RaySkip skip = [&](EntityId id) { return skipped.count(id) > 0; };
    std::vector<Vec3> o, d;
    for (int r = 0; r < 200; ++r) {
      const Box& aim = boxes[r % boxes.size()];
      o.push_back(Vec3(12 * u(rng), 12 * u(rng), 12 * u(rng)));
      d.push_back(aim.centre + 0.5 * aim.half.cwiseProduct(Vec3(u(rng), u(rng), u(rng))) - o.back());
    }
    const auto live = w.raycast_batch(o, d, 100, &skip);
    const auto frozen = w.freeze_rays()->raycast_batch(o, d, 100, &skip);
    for (size_t r = 0; r < o.size(); ++r) {
      const Vec3 dir = d[r].normalized();
      double best = 1e9;
      EntityId want = kNoEntity;
      bool close_call = false;
      for (const Box& b : boxes) {
        double t, m;
        if (!enters(b, o[r], dir, t, m)) continue;
        if (m < 1e-3) close_call = true;  // grazes an edge: either answer is right in floats
        if (skipped.count(b.id)) continue;
        if (std::abs(t - best) < 1e-4) close_call = true;  // two entered at once: a tie in floats
        if (t < best) best = t, want = b.id;
      }
      if (close_call) continue;
      ++checked;
      for (const auto* hits : {&live, &frozen}) {
        const auto& h = (*hits)[r];
        ASSERT_EQ(h ? h->entity : kNoEntity, want)
            << "seed " << seed << ", ray " << r << (hits == &live ? " (live)" : " (frozen)");
        if (h) {
          EXPECT_NEAR(h->distance, best, 1e-4) << "seed " << seed << ", ray " << r;
        }
      }
    }
  }
  EXPECT_GT(checked, 30 * 200 / 2);  // most rays decide it
}

TEST(Rays, PropertySharedPrototypesFollowAddsMovesAndRemovesInAnyOrder) {
  // Entities of three shape lists (so that each list's prototype is shared by many, world.cpp's
  // ray mirror), each on a lane of its own (y = its slot) at a random x: a ray down the lane
  // from x = -50 hits it at its near face, or nothing when the lane is empty. Adds, moves,
  // removes, casts and freezes come in a random order; a frozen view keeps answering for its
  // moment while the world changes.
  const Vec3 halves[3] = {Vec3(0.2, 0.2, 0.2), Vec3(0.4, 0.1, 0.3), Vec3(0.1, 0.3, 0.1)};
  for (unsigned seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    SteppedWorld w;
    const int lanes = 12;
    struct Slot {
      EntityId id = kNoEntity;
      int kind = 0;
      double x = 0;
    };
    std::vector<Slot> slot(lanes);
    int made = 0;
    auto expected = [&](const std::vector<Slot>& s, int lane) {
      return s[lane].id == kNoEntity ? -1.0 : 50 + s[lane].x - halves[s[lane].kind].x();
    };
    std::vector<Vec3> o, d;
    for (int lane = 0; lane < lanes; ++lane) {
      o.push_back(Vec3(-50, lane, 0));
      d.push_back(Vec3(1, 0, 0));
    }
    auto check = [&](const std::vector<std::optional<RayHit>>& hits, const std::vector<Slot>& s, const char* what) {
      for (int lane = 0; lane < lanes; ++lane) {
        const double want = expected(s, lane);
        ASSERT_EQ(bool(hits[lane]), want >= 0) << what << ", lane " << lane;
        if (want < 0) continue;
        EXPECT_EQ(hits[lane]->entity, s[lane].id) << what << ", lane " << lane;
        EXPECT_NEAR(hits[lane]->distance, want, 1e-4) << what << ", lane " << lane;
      }
    };
    std::shared_ptr<const RayView> frozen;
    std::vector<Slot> at_freeze;
    for (int op = 0; op < 120; ++op) {
      const int lane = int(u(rng) * lanes);
      const double r = u(rng);
      Slot& s = slot[lane];
      if (r < 0.35 && s.id == kNoEntity) {
        s.kind = int(u(rng) * 3);
        s.x = 10 * u(rng);
        s.id = w.add(shape_entity("e" + std::to_string(made++), Shape::box(2 * halves[s.kind]), at(s.x, lane, 0),
                                  BodyType::Kinematic));
      } else if (r < 0.55 && s.id != kNoEntity) {
        w.remove(s.id);
        s.id = kNoEntity;
      } else if (r < 0.75 && s.id != kNoEntity) {
        s.x = 10 * u(rng);
        w.set_local_pose(s.id, at(s.x, lane, 0));
      } else if (r < 0.85) {
        frozen = w.freeze_rays();
        at_freeze = slot;
      } else {
        check(w.raycast_batch(o, d, 100), slot, "live");
      }
      if (frozen) check(frozen->raycast_batch(o, d, 100), at_freeze, "frozen");
      if (::testing::Test::HasFailure()) return;
    }
    check(w.raycast_batch(o, d, 100), slot, "live, at the end");
  }
}
