// Issue 14, item 1: what used to abort the process inside ODE is refused by World::add (the last
// gate, which C++ devices reach without the scene parser), and ODE's own checks throw.
#include <gtest/gtest.h>

#include <ode/ode.h>

#include "emulator/world.hpp"

using namespace emu;

namespace {

EntitySpec body(const std::string& name, const Shape& s, double mass = 1, const Pose& pose = Pose()) {
  EntitySpec e;
  e.name = name;
  e.body = BodyType::Dynamic;
  e.shapes.push_back(s);
  e.mass = mass;
  e.pose = pose;
  return e;
}

std::string refusal(World& w, const EntitySpec& e) {
  try {
    w.add(e);
  } catch (const std::invalid_argument& err) {
    return err.what();
  }
  return "";
}

}  // namespace

TEST(WorldLimits, WhatOdeWouldAssertOnIsRefusedByName) {
  SteppedWorld w;
  Pose q_huge;
  q_huge.q.coeffs() << 1e308, 0, 0, 1;  // what /spawner/spawn once passed on
  EXPECT_NE(refusal(w, body("q", Shape::box(Vec3(0.1, 0.1, 0.1)), 1, q_huge)).find("entity 'q': orientation"),
            std::string::npos);
  EXPECT_NE(refusal(w, body("s", Shape::box(Vec3(1e308, 0.1, 0.1)))).find("entity 's': a box side must be in"),
            std::string::npos);
  EXPECT_NE(refusal(w, body("m", Shape::sphere(0.1), 1e308)).find("entity 'm': mass must be in"), std::string::npos);
  EXPECT_NE(refusal(w, body("t", Shape::sphere(0.1), 1e-300)).find("mass must be in"), std::string::npos);
  EXPECT_NE(refusal(w, body("x", Shape::sphere(0.1), 1, Pose(Vec3(1e308, 0, 0), Quat::Identity())))
                .find("beyond the 10000 m"),
            std::string::npos);
  EXPECT_EQ(w.entity_count(), 0u);
  // and the world works on
  EntityId ok = w.add(body("ok", Shape::sphere(0.1), 1, Pose(Vec3(0, 0, 1), Quat::Identity())));
  for (std::uint64_t f = 1; f <= 10; ++f) w.step(5, f);
  EXPECT_LT(w.world_pose(ok).p.z(), 1.0);
  EXPECT_THROW(w.set_local_pose(ok, Pose(Vec3(0, 0, 1e308), Quat::Identity())), std::invalid_argument);
  EXPECT_THROW(w.set_velocity(ok, Vec3(1e308, 0, 0), Vec3::Zero()), std::invalid_argument);
}

TEST(WorldLimits, AnEntityWithMoreShapesThanItsGeomsCanBeNumberedIsRefused) {
  // a geom's index among its entity's is part of its key (world.cpp): 20 bits of it
  SteppedWorld w;
  EntitySpec many = body("many", Shape::sphere(0.01));
  many.shapes.assign(std::size_t(SceneLimits::max_shapes) + 1, Shape::sphere(0.01));
  EXPECT_NE(refusal(w, many).find("entity 'many': 65537 shapes, more than the 65536 an entity may have"),
            std::string::npos);
  many.shapes.resize(std::size_t(SceneLimits::max_shapes));
  EXPECT_EQ(refusal(w, many), "");
}

TEST(WorldLimits, OdeErrorsThrowInsteadOfAborting) {
  SteppedWorld w;  // installs the handlers
  dMass m;
  dMassSetSphere(&m, 1, 0.1);
  m.c[0] = 1;  // ODE insists the centre of mass is at the body origin
  dWorldID world = dWorldCreate();
  dBodyID b = dBodyCreate(world);
  EXPECT_THROW(dBodySetMass(b, &m), PhysicsError);
  dWorldDestroy(world);
}

// Issue 14, item 1: a body made inside the floor is found (and refused by the spawner), one
// resting on it is not.
TEST(WorldLimits, DeepestOverlapFindsABodyInsideTheFloor) {
  SteppedWorld w;
  EntitySpec floor;
  floor.name = "floor";
  floor.shapes.push_back(Shape::box(Vec3(4, 4, 0.1), Pose(Vec3(0, 0, -0.05), Quat::Identity())));
  w.add(floor);
  EntityId sunk = w.add(body("sunk", Shape::box(Vec3(0.2, 0.2, 0.2)), 1, Pose(Vec3(0, 0, 0), Quat::Identity())));
  const World::Overlap o = w.deepest_overlap(sunk);
  EXPECT_NEAR(o.depth, 0.1, 1e-6);
  EXPECT_EQ(o.other, w.id_of("floor"));
  EntityId resting =
      w.add(body("resting", Shape::box(Vec3(0.2, 0.2, 0.2)), 1, Pose(Vec3(1, 0, 0.1), Quat::Identity())));
  EXPECT_LT(w.deepest_overlap(resting).depth, 1e-6);
  EntityId apart = w.add(body("apart", Shape::sphere(0.1), 1, Pose(Vec3(-1, 0, 1), Quat::Identity())));
  EXPECT_EQ(w.deepest_overlap(apart).other, kNoEntity);
}
