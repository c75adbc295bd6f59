// The world: poses and parenting, bodies on ODE, sensing volumes and contact begin/end.
#include <gtest/gtest.h>

#include <set>

#include "emulator/world.hpp"

#include "scene_text.hpp"

using namespace emu;
using emu::testing::at;

namespace {

EntitySpec box(const std::string& name, BodyType body, const Vec3& size, const Pose& pose,
               const std::string& parent = "") {
  EntitySpec s;
  s.name = name;
  s.body = body;
  s.shapes.push_back(Shape::box(size));
  s.pose = pose;
  s.parent = parent;
  return s;
}

void run(SteppedWorld& w, int frames, std::uint64_t& frame) {
  for (int i = 0; i < frames; ++i) w.step(5, ++frame);
}

}  // namespace

TEST(World, ParentingComposesPosesAndChildrenFollow) {
  SteppedWorld w;
  EntityId carrier = w.add(
      box("carrier", BodyType::Kinematic, Vec3(1, 1, 0.1), Pose::from_xyz_rpy(Vec3(1, 0, 0), Vec3(0, 0, M_PI / 2))));
  EntityId hook = w.add(box("hook", BodyType::Static, Vec3(0.1, 0.1, 0.1), at(0.5, 0, 0), "carrier"));
  EXPECT_NEAR((w.world_pose(hook).p - Vec3(1, 0.5, 0)).norm(), 0, 1e-12);
  w.set_local_pose(carrier, at(3, 0, 0));
  EXPECT_NEAR((w.world_pose(hook).p - Vec3(3.5, 0, 0)).norm(), 0, 1e-12);
  EXPECT_FALSE(w.get(hook)->static_chain);  // it rides on something that moves
  EXPECT_EQ(w.moving_count(), 2u);
  // what hangs below an entity is within it; the entity is within itself; nothing else is
  EntityId tag = w.add(box("tag", BodyType::Static, Vec3(0.01, 0.01, 0.01), at(0, 0, 0.1), "hook"));
  EXPECT_TRUE(w.is_within(tag, carrier));
  EXPECT_TRUE(w.is_within(hook, carrier));
  EXPECT_TRUE(w.is_within(carrier, carrier));
  EXPECT_FALSE(w.is_within(carrier, hook));
  EXPECT_FALSE(w.is_within(kNoEntity, carrier));
  // a static entity cannot be moved, and says so
  EntityId floor = w.add(box("floor", BodyType::Static, Vec3(10, 10, 0.1), at(0, 0, -0.05)));
  try {
    w.set_local_pose(floor, at(1, 0, 0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "entity 'floor' is static: make it kinematic to move it");
  }
  // removing a parent removes its children
  w.remove(carrier);
  EXPECT_EQ(w.find("hook"), nullptr);
  EXPECT_EQ(w.entity_count(), 1u);
}

TEST(World, BadSpecsAreRefusedByName) {
  SteppedWorld w;
  w.add(box("a", BodyType::Static, Vec3(1, 1, 1), at(0, 0, 0)));
  EXPECT_THROW(w.add(box("a", BodyType::Static, Vec3(1, 1, 1), at(0, 0, 0))), std::invalid_argument);
  EXPECT_THROW(w.add(box("b", BodyType::Static, Vec3(1, 1, 1), at(0, 0, 0), "nobody")), std::invalid_argument);
  EntitySpec nan = box("c", BodyType::Dynamic, Vec3(1, 1, 1), at(0, 0, NAN));
  EXPECT_THROW(w.add(nan), std::invalid_argument);
}

TEST(World, DynamicBoxFallsAndRestsOnTheFloor) {
  SteppedWorld w;
  w.add(box("floor", BodyType::Static, Vec3(10, 10, 0.1), at(0, 0, -0.05)));
  EntitySpec s = box("crate", BodyType::Dynamic, Vec3(0.2, 0.2, 0.2), at(0, 0, 1.0));
  s.mass = 2;
  EntityId crate = w.add(s);
  std::uint64_t frame = 0;
  run(w, 20, frame);  // 0.2 s of free fall: z = 1 - g t^2 / 2
  EXPECT_NEAR(w.world_pose(crate).p.z(), 1.0 - 0.5 * 9.81 * 0.2 * 0.2, 0.01);
  EXPECT_EQ(w.get(crate)->moved_frame, frame);
  run(w, 200, frame);
  EXPECT_NEAR(w.world_pose(crate).p.z(), 0.1, 0.003);  // resting on its face
  EXPECT_NEAR(w.world_pose(crate).p.head<2>().norm(), 0, 1e-3);
}

TEST(World, CompoundCentreOfMassIsHandled) {
  // A dumbbell whose shapes are off the entity origin: the entity pose must not jump at creation.
  SteppedWorld w(PhysicsSettings{Vec3::Zero()});
  EntitySpec s;
  s.name = "dumbbell";
  s.body = BodyType::Dynamic;
  s.shapes = {Shape::sphere(0.1, at(1, 0, 0)), Shape::sphere(0.1, at(2, 0, 0))};
  s.pose = at(0, 0, 5);
  EntityId d = w.add(s);
  std::uint64_t frame = 0;
  run(w, 10, frame);
  EXPECT_NEAR((w.world_pose(d).p - Vec3(0, 0, 5)).norm(), 0, 1e-9);
}

TEST(World, SensorReportsBeginAndEndWithoutPushing) {
  SteppedWorld w;
  w.add(box("floor", BodyType::Static, Vec3(10, 10, 0.1), at(0, 0, -0.05)));
  EntitySpec sensor = box("gate", BodyType::Static, Vec3(1, 1, 0.2), at(0, 0, 0.5));
  sensor.sensor = true;
  EntityId gate = w.add(sensor);
  w.set_contact_events(gate, true);
  EntityId crate = w.add(box("crate", BodyType::Dynamic, Vec3(0.1, 0.1, 0.1), at(0, 0, 1.0)));
  std::uint64_t frame = 0;
  std::uint64_t begin_frame = 0, end_frame = 0;
  for (int i = 0; i < 100; ++i) {
    w.step(5, ++frame);
    for (const auto& e : w.take_pair_events()) {
      EXPECT_TRUE((e.a == gate && e.b == crate) || (e.a == crate && e.b == gate));
      if (e.begin)
        begin_frame = frame;
      else
        end_frame = frame;
    }
  }
  // it falls through the volume (no contact force) and lands on the floor
  ASSERT_GT(begin_frame, 0u);
  ASSERT_GT(end_frame, begin_frame);
  EXPECT_NEAR(w.world_pose(crate).p.z(), 0.05, 0.003);
  EXPECT_TRUE(w.overlaps(gate).empty());
  // the sensor does not sense the static floor although its events are on
  EXPECT_TRUE(w.overlaps(gate).empty());
}

TEST(World, OneCollisionGroupNeverMeetsItself) {
  // three overlapping kinematic links, two of one robot: only the pairs across groups meet
  SteppedWorld w;
  EntitySpec upper = box("arm/upper", BodyType::Kinematic, Vec3(0.4, 0.1, 0.1), at(0, 0, 1));
  EntitySpec fore = box("arm/fore", BodyType::Kinematic, Vec3(0.4, 0.1, 0.1), at(0.3, 0, 1));
  upper.collision_group = fore.collision_group = "arm";
  const EntityId a = w.add(upper), b = w.add(fore);
  const EntityId c = w.add(box("post", BodyType::Kinematic, Vec3(0.1, 0.1, 0.4), at(0.2, 0, 1)));
  for (EntityId id : {a, b, c}) w.set_contact_events(id, true);
  std::uint64_t frame = 0;
  w.step(1, ++frame);
  std::set<std::pair<EntityId, EntityId>> met;
  for (const auto& e : w.take_pair_events()) met.insert({std::min(e.a, e.b), std::max(e.a, e.b)});
  EXPECT_EQ(met, (std::set<std::pair<EntityId, EntityId>>{{std::min(a, c), std::max(a, c)},
                                                          {std::min(b, c), std::max(b, c)}}));
  // and no contact force either: a body of the group falls through a floor of the group
  EntitySpec floor = box("cell/floor", BodyType::Static, Vec3(2, 2, 0.1), at(5, 0, -0.05));
  EntitySpec part = box("cell/part", BodyType::Dynamic, Vec3(0.1, 0.1, 0.1), at(5, 0, 0.2));
  floor.collision_group = part.collision_group = "cell";
  w.add(floor);
  const EntityId fell = w.add(part);
  run(w, 60, frame);
  EXPECT_LT(w.world_pose(fell).p.z(), -0.5);
}

TEST(World, RemovedEntityEndsItsContacts) {
  SteppedWorld w;
  EntitySpec sensor = box("zone", BodyType::Static, Vec3(1, 1, 1), at(0, 0, 0));
  sensor.sensor = true;
  EntityId zone = w.add(sensor);
  w.set_contact_events(zone, true);
  EntityId k = w.add(box("cart", BodyType::Kinematic, Vec3(0.1, 0.1, 0.1), at(0, 0, 0)));
  std::uint64_t frame = 0;
  w.step(1, ++frame);
  auto ev = w.take_pair_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_TRUE(ev[0].begin);
  EXPECT_EQ(w.overlaps(zone), std::vector<EntityId>{k});
  w.remove(k);
  ev = w.take_pair_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_FALSE(ev[0].begin);
  EXPECT_EQ(ev[0].b_name, "cart");  // named although gone
  EXPECT_TRUE(w.overlaps(zone).empty());
}

TEST(World, KinematicPushesDynamic) {
  SteppedWorld w;
  w.add(box("floor", BodyType::Static, Vec3(10, 10, 0.1), at(0, 0, -0.05)));
  EntityId pusher = w.add(box("pusher", BodyType::Kinematic, Vec3(0.1, 1, 0.3), at(-0.5, 0, 0.15)));
  EntityId crate = w.add(box("crate", BodyType::Dynamic, Vec3(0.2, 0.2, 0.2), at(0, 0, 0.1)));
  std::uint64_t frame = 0;
  run(w, 50, frame);  // settle; the crate may fall asleep
  for (int i = 1; i <= 100; ++i) {
    w.set_local_pose(pusher, at(-0.5 + 0.005 * i, 0, 0.15));
    w.step(5, ++frame);
  }
  // the pusher's front face ends at x = 0.5 - 0.05 + 0.05 = 0.05 ... the crate's back must be ahead of it
  EXPECT_GT(w.world_pose(crate).p.x() - 0.1, w.world_pose(pusher).p.x() + 0.05 - 0.01);
}

TEST(World, KinematicVelocityMovesItAndCarriesWhatRestsOnIt) {
  SteppedWorld w;
  EntityId plate = w.add(box("plate", BodyType::Kinematic, Vec3(4, 1, 0.1), at(0, 0, 0.5)));
  EntityId crate = w.add(box("crate", BodyType::Dynamic, Vec3(0.2, 0.2, 0.2), at(0, 0, 0.65)));
  std::uint64_t frame = 0;
  run(w, 50, frame);  // settle on the plate
  const double x0 = w.world_pose(crate).p.x();
  w.set_velocity(plate, Vec3(0.5, 0, 0), Vec3::Zero());
  EXPECT_EQ(w.linear_velocity(plate), Vec3(0.5, 0, 0));
  run(w, 100, frame);  // 1 s at 100 frames of 5 x 2 ms
  EXPECT_NEAR(w.world_pose(plate).p.x(), 0.5, 1e-9);
  EXPECT_NEAR(w.world_pose(crate).p.x() - x0, 0.5, 0.05);  // friction carried it along
  EXPECT_NEAR(w.world_pose(crate).p.z(), 0.65, 0.01);
  // a turning plate: 90 degrees in one second
  w.set_velocity(plate, Vec3::Zero(), Vec3(0, 0, M_PI / 2));
  run(w, 100, frame);
  EXPECT_NEAR((w.world_pose(plate).q * Vec3::UnitX() - Vec3::UnitY()).norm(), 0, 1e-6);
}

namespace {
// A kinematic plate with `crates` crates settled on it, and other kinematic boxes so that the
// kinematic space is larger or smaller than the dynamic one (ODE's pair order depends on it).
struct PlateWithCrates {
  SteppedWorld w;
  std::vector<EntityId> ids;
  EntityId plate;
  std::uint64_t frame = 0;
  explicit PlateWithCrates(int crates) {
    plate = w.add(box("plate", BodyType::Kinematic, Vec3(4, 2, 0.1), at(0, 0, 0.5)));
    for (int k = 0; k < 3 - crates + 1; ++k)
      w.add(box("other_plate_" + std::to_string(k), BodyType::Kinematic, Vec3(0.1, 0.1, 0.1), at(10 + k, 0, 0)));
    for (int i = 0; i < crates; ++i)
      ids.push_back(
          w.add(box("crate" + std::to_string(i), BodyType::Dynamic, Vec3(0.2, 0.2, 0.2), at(-1 + i, 0, 0.65))));
    run(w, 30, frame);
  }
};
}  // namespace

TEST(World, KinematicVelocityLiftsWhatRestsOnIt) {
  // The normal part of a kinematic surface's velocity: a rising plate carries its load up at its
  // own speed (not by penetrating it once a frame), whichever way round ODE hands the pair over.
  for (int crates : {3, 1}) {
    PlateWithCrates rig(crates);
    auto& [w, ids, plate, frame] = rig;
    const double gap0 = w.world_pose(ids[0]).p.z() - w.world_pose(plate).p.z();
    w.set_velocity(plate, Vec3(0, 0, 0.2), Vec3::Zero());
    run(w, 10, frame);
    for (EntityId id : ids) {
      EXPECT_NEAR(w.linear_velocity(id).z(), 0.2, 0.01) << crates << " crates";
      EXPECT_NEAR(w.world_pose(id).p.z() - w.world_pose(plate).p.z(), gap0, 0.002) << crates << " crates";
    }
  }
}

TEST(World, SurfaceMotionHoldsWhicheverSpaceIsLarger) {
  // ODE hands the pair over in an order that depends on which broad-phase space is larger:
  // the drag must be right both ways.
  for (int crates : {3, 1}) {
    PlateWithCrates rig(crates);
    auto& [w, ids, plate, frame] = rig;
    std::vector<double> x0;
    for (EntityId id : ids) x0.push_back(w.world_pose(id).p.x());
    w.set_velocity(plate, Vec3(0, 0.4, 0), Vec3::Zero());
    run(w, 100, frame);
    for (size_t i = 0; i < ids.size(); ++i) {
      EXPECT_NEAR(w.world_pose(ids[i]).p.y(), 0.4, 0.05) << crates << " crates";
      EXPECT_NEAR(w.world_pose(ids[i]).p.x(), x0[i], 0.02);
    }
  }
}

TEST(World, RestoredItRepeatsItsFirstRunBitForBit) {
  // Dynamic boxes tumble onto a floor and a kinematic paddle; in between, entities are made and
  // one of the marked ones is removed. Restored, the world has its marked entities again (the
  // removed one under its old id) and steps exactly as it did.
  SteppedWorld w;
  w.add(box("floor", BodyType::Static, Vec3(10, 10, 0.1), at(0, 0, -0.05)));
  const EntityId paddle = w.add(box("paddle", BodyType::Kinematic, Vec3(0.1, 1, 0.2), at(-0.4, 0, 0.1)));
  std::vector<EntityId> crates;
  for (int i = 0; i < 6; ++i)
    crates.push_back(
        w.add(box("crate" + std::to_string(i), BodyType::Dynamic, Vec3(0.2, 0.2, 0.2),
                  Pose(Vec3(0.05 * i, 0.03 * i, 0.3 + 0.25 * i), Quat(Eigen::AngleAxisd(0.3 * i, Vec3::UnitX()))))));
  w.mark_initial();
  auto run_once = [&](std::uint64_t& frame) {
    std::vector<Pose> trace;
    w.set_velocity(paddle, Vec3(0.3, 0, 0), Vec3::Zero());
    for (int f = 0; f < 120; ++f) {
      if (f == 40) w.add(box("late_" + std::to_string(frame), BodyType::Dynamic, Vec3(0.1, 0.1, 0.1), at(0, 0, 1.5)));
      if (f == 60 && w.get(crates[5])) w.remove(crates[5]);
      w.step(5, ++frame);
      for (EntityId id : crates)
        if (w.get(id)) trace.push_back(w.world_pose(id));
    }
    return trace;
  };
  std::uint64_t frame = 0;
  const auto first = run_once(frame);
  const size_t before = w.entity_count();
  w.restore_initial();
  EXPECT_EQ(w.entity_count(), before);  // the late box went, crate5 came back
  ASSERT_NE(w.get(crates[5]), nullptr);
  EXPECT_EQ(w.get(crates[5])->name(), "crate5");
  EXPECT_EQ(w.linear_velocity(paddle), Vec3::Zero());
  const auto second = run_once(frame);
  ASSERT_EQ(first.size(), second.size());
  for (size_t i = 0; i < first.size(); ++i) {
    ASSERT_EQ(first[i].p, second[i].p) << "pose " << i;
    ASSERT_EQ(first[i].q.coeffs(), second[i].q.coeffs()) << "pose " << i;
  }
}

TEST(World, ContactEventsSwitchedOnAndOffLeaveTheRunAsItWas) {
  // A geom's place in the order in which pairs meet rides in its category bits next to its
  // collision categories (world.cpp), which listening for contacts changes: switched on and off
  // mid-run, a crate's events must leave every pose bit for bit what it is in a run without.
  auto run_once = [](bool switch_events) {
    SteppedWorld w;
    w.add(box("floor", BodyType::Static, Vec3(10, 10, 0.1), at(0, 0, -0.05)));
    std::vector<EntityId> crates;
    for (int i = 0; i < 6; ++i)
      crates.push_back(
          w.add(box("crate" + std::to_string(i), BodyType::Dynamic, Vec3(0.2, 0.2, 0.2),
                    Pose(Vec3(0.04 * i, 0.03 * i, 0.15 + 0.21 * i), Quat(Eigen::AngleAxisd(0.2 * i, Vec3::UnitX()))))));
    std::vector<Pose> trace;
    std::uint64_t frame = 0;
    for (int f = 0; f < 120; ++f) {
      if (switch_events && f == 10) w.set_contact_events(crates[2], true);
      if (switch_events && f == 60) w.set_contact_events(crates[2], false);
      w.step(5, ++frame);
      for (EntityId id : crates) trace.push_back(w.world_pose(id));
    }
    return trace;
  };
  const auto plain = run_once(false), switched = run_once(true);
  ASSERT_EQ(plain.size(), switched.size());
  for (size_t i = 0; i < plain.size(); ++i) {
    ASSERT_EQ(plain[i].p, switched[i].p) << "pose " << i;
    ASSERT_EQ(plain[i].q.coeffs(), switched[i].q.coeffs()) << "pose " << i;
  }
}
