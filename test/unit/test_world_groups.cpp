// Collision groups and who meets whom: a property over seeded random worlds of kinematic
// boxes (some in groups, some listening for contacts), sensors and statics, moved and removed
// at random. What the world reports touching must be, frame by frame, what a brute-force test
// of every pair says: boxes that overlap, of different entities and groups, that either side
// listens to. A group's kinematic geoms share a broad-phase space of their own (world.cpp), so
// this checks that the space hides nothing and that removing a group's last member is clean.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "emulator/world.hpp"

using namespace emu;

namespace {

enum class Kind { Static, Kinematic, Sensor };

struct Thing {
  EntityId id;
  Kind kind;
  bool listens;
  int group;  // 0: none
  Vec3 centre, size;
};

// Separated or overlapping by at least `margin` on the axis that decides: ODE's box test and
// this one agree away from touching faces.
bool overlap(const Thing& a, const Thing& b, double margin, bool& clear) {
  bool inside = true;
  clear = true;
  double worst = 1e9;
  for (int k = 0; k < 3; ++k) {
    const double gap = std::abs(a.centre[k] - b.centre[k]) - (a.size[k] + b.size[k]) / 2;
    if (gap > 0) inside = false;
    worst = std::min(worst, std::abs(gap));
  }
  if (!inside) {  // apart: decided by the largest gap
    double largest = -1e9;
    for (int k = 0; k < 3; ++k)
      largest = std::max(largest, std::abs(a.centre[k] - b.centre[k]) - (a.size[k] + b.size[k]) / 2);
    clear = largest > margin;
  } else {
    clear = worst > margin;
  }
  return inside;
}

// Whether the world is meant to report the pair (world.cpp's collision categories): a sensor
// senses what moves; a kinematic entity meets another kinematic one or a static only if it
// listens; statics never meet each other.
bool reported(const Thing& a, const Thing& b) {
  if (a.group && a.group == b.group) return false;
  if (a.kind == Kind::Static && b.kind == Kind::Static) return false;
  if (a.kind == Kind::Sensor || b.kind == Kind::Sensor) {
    const Thing& other = a.kind == Kind::Sensor ? b : a;
    return other.kind != Kind::Static && (a.listens || b.listens) &&
           !(a.kind == Kind::Sensor && b.kind == Kind::Sensor);
  }
  return a.listens || b.listens;
}

std::uint64_t key(EntityId a, EntityId b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

}  // namespace

TEST(WorldGroups, PropertyWhatTouchesIsWhatOverlapsAcrossGroups) {
  for (unsigned seed = 1; seed <= 60; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    SteppedWorld w;
    std::map<EntityId, Thing> things;
    const int n = 10 + int(u(rng) * 40), groups = 1 + int(u(rng) * 4);
    const double span = 0.6 + u(rng) * 2;  // small spans crowd the boxes
    auto random_centre = [&] { return Vec3(u(rng) * span, u(rng) * span, u(rng) * 0.5); };
    for (int i = 0; i < n; ++i) {
      Thing t;
      const double r = u(rng);
      t.kind = r < 0.2 ? Kind::Static : r < 0.3 ? Kind::Sensor : Kind::Kinematic;
      t.listens = t.kind == Kind::Sensor || (t.kind == Kind::Kinematic && u(rng) < 0.5);
      t.group = t.kind == Kind::Static ? 0 : int(u(rng) * (groups + 1));
      t.centre = random_centre();
      t.size = Vec3(0.05 + u(rng) * 0.3, 0.05 + u(rng) * 0.3, 0.05 + u(rng) * 0.3);
      EntitySpec s;
      s.name = "thing_" + std::to_string(i);
      s.body = t.kind == Kind::Static ? BodyType::Static : BodyType::Kinematic;
      s.sensor = t.kind == Kind::Sensor;
      s.shapes.push_back(Shape::box(t.size));
      s.pose = Pose(t.centre, Quat::Identity());
      if (t.group) s.collision_group = "group_" + std::to_string(t.group);
      t.id = w.add(s);
      if (t.listens) w.set_contact_events(t.id, true);
      things[t.id] = t;
    }
    std::set<std::uint64_t> touching;
    for (std::uint64_t frame = 1; frame <= 12; ++frame) {
      // move some, remove some (a whole group at once now and then: a robot taken away)
      for (auto& [id, t] : things)
        if (t.kind != Kind::Static && u(rng) < 0.5) {
          t.centre = random_centre();
          w.set_local_pose(id, Pose(t.centre, Quat::Identity()));
        }
      if (u(rng) < 0.3) {
        const int gone = 1 + int(u(rng) * groups);
        for (auto it = things.begin(); it != things.end();)
          if (it->second.group == gone) {
            w.remove(it->first);
            it = things.erase(it);
          } else {
            ++it;
          }
      }
      w.step(1, frame);
      for (const auto& e : w.take_pair_events()) {
        if (e.begin)
          touching.insert(key(e.a, e.b));
        else
          touching.erase(key(e.a, e.b));
      }
      std::set<std::uint64_t> expected;
      bool decided = true;
      for (auto a = things.begin(); a != things.end(); ++a)
        for (auto b = std::next(a); b != things.end(); ++b) {
          bool clear;
          const bool inside = overlap(a->second, b->second, 1e-4, clear);
          if (!reported(a->second, b->second)) continue;
          if (!clear) decided = false;  // a box face on a face: either answer is right
          if (inside) expected.insert(key(a->first, b->first));
        }
      if (!decided) continue;
      ASSERT_EQ(touching, expected) << "frame " << frame << ", " << things.size() << " things";
    }
  }
}

TEST(WorldGroups, AGroupKeepsItsSpaceWhenTheKinematicBroadPhaseBecomesAQuadtree) {
  // past kQuadtreeAbove kinematic geoms mark_initial() moves them into a quadtree: a group's
  // space goes along, and still meets what its listening links touch, and nothing of itself
  SteppedWorld w;
  auto kinematic = [](const std::string& name, const Vec3& at, const std::string& group) {
    EntitySpec s;
    s.name = name;
    s.body = BodyType::Kinematic;
    s.shapes.push_back(Shape::box(Vec3(0.2, 0.2, 0.2)));
    s.pose = Pose(at, Quat::Identity());
    s.collision_group = group;
    return s;
  };
  for (int i = 0; i < 2100; ++i)  // apart from each other and from the arm
    w.add(kinematic("crate_" + std::to_string(i), Vec3(10 + (i % 50), 10 + (i / 50), 0), ""));
  const EntityId upper = w.add(kinematic("arm/upper", Vec3(0, 0, 1), "arm"));
  const EntityId fore = w.add(kinematic("arm/fore", Vec3(0.15, 0, 1), "arm"));  // overlaps upper
  const EntityId post = w.add(kinematic("post", Vec3(-0.15, 0, 1), ""));        // overlaps upper
  EntitySpec wall;
  wall.name = "wall";
  wall.shapes.push_back(Shape::box(Vec3(0.2, 0.2, 0.2)));
  wall.pose = Pose(Vec3(0.3, 0, 1), Quat::Identity());  // overlaps fore
  const EntityId wall_id = w.add(wall);
  w.set_contact_events(upper, true);
  w.set_contact_events(fore, true);
  w.mark_initial();
  std::set<std::pair<EntityId, EntityId>> met;
  for (std::uint64_t frame = 1; frame <= 2; ++frame) {
    w.step(1, frame);
    for (const auto& e : w.take_pair_events())
      if (e.begin) met.insert({std::min(e.a, e.b), std::max(e.a, e.b)});
  }
  EXPECT_EQ(met, (std::set<std::pair<EntityId, EntityId>>{{std::min(upper, post), std::max(upper, post)},
                                                          {std::min(fore, wall_id), std::max(fore, wall_id)}}));
}
