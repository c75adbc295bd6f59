// Workpieces in a world stepped headless: the paper's 11 steps of a new workpiece (section
// 5.1.2), release in collision, no creep once settled, riding a turntable, the body pool.
#include <gtest/gtest.h>

#include "plant.hpp"

using namespace emu;
using State = WorkpieceManager::State;

using Cell = emu::testing::Plant;

namespace {
// A scene with the demonstrator's workpiece types and more (YAML text).
std::string scene_file(const std::string& text) {
  return "include: [" EMULATOR_MODELS_DIR "/workpieces/types.yaml]\n" + text;
}
}  // namespace

TEST(Workpieces, TheElevenStepsOfANewWorkpiece) {
  Cell c(EMULATOR_MODELS_DIR "/cells/cnc_cell.yaml");
  const Pose outlet(Vec3(0.35, 0, 0.85), Quat::Identity());
  const size_t bodies_before = c.workpieces().bodies("bracket");
  // (1)-(2) an order reaches the producer, which has the manager create a skin
  const std::uint32_t id = c.workpieces().create("bracket", outlet, "test");
  const auto* w = c.workpieces().get(id);
  ASSERT_NE(w, nullptr);
  // (3) the skin exists, named and tagged
  const Entity* skin = c.world().get(w->skin);
  ASSERT_NE(skin, nullptr);
  EXPECT_EQ(skin->name(), "workpiece_" + std::to_string(id));
  EXPECT_EQ(skin->spec.tags.at("workpiece_type"), "bracket");
  // (4)-(6) it reported to the manager; the pool allocated a free body of its type
  EXPECT_EQ(w->state, State::Dynamic);
  ASSERT_NE(w->body, kNoEntity);
  EXPECT_EQ(c.world().get(w->body)->name(), "body_pool/bracket/1");
  EXPECT_EQ(c.workpieces().bodies("bracket"), bodies_before);  // from the pool, none made
  // (7)-(9) the body took the skin's pose; (10) the skin is parented to the body
  EXPECT_NEAR((c.world().world_pose(w->body).p - outlet.p).norm(), 0, 1e-9);
  EXPECT_EQ(skin->parent, w->body);
  EXPECT_NEAR((c.world().world_pose(w->skin).p - outlet.p).norm(), 0, 1e-9);
  // (11) dynamics resume: it falls
  EXPECT_TRUE(c.world().is_active(w->body));
  c.run(0.1);
  EXPECT_LT(c.world().world_pose(c.workpieces().get(id)->skin).p.z(), 0.85 - 0.03);
  // then it lands in box_a, settles and freezes onto it; the body goes back to the pool
  c.run(3.0);
  w = c.workpieces().get(id);
  EXPECT_EQ(w->state, State::Frozen);
  EXPECT_EQ(c.world().get(w->support)->name(), "tt_1/box_a");
  EXPECT_EQ(w->body, kNoEntity);
  EXPECT_EQ(c.world().get(w->skin)->parent, w->support);
  const Vec3 at = c.world().world_pose(w->skin).p;
  EXPECT_NEAR(at.x(), 0.35, 0.15);
  EXPECT_LT(at.z(), 0.5 + 0.01 + 0.05);  // on the box floor (0.51), not in the air
  EXPECT_FALSE(c.world().is_active(c.world().id_of("body_pool/bracket/1")));
  EXPECT_EQ(c.event_names("workpieces"), (std::vector<std::string>{"created", "dynamic", "frozen"}));
}

TEST(Workpieces, ReleasedInCollisionFreezesAtOnceOntoWhatItTouches) {
  Cell c(scene_file(R"(
entities:
  - name: carrier
    body: kinematic
    pose: {xyz: [0, 0, 2]}
    shapes: [{box: [0.4, 0.05, 0.4]}]
  - name: carrier/hook_1
    parent: carrier
    pose: {xyz: [0.1, 0, -0.25]}
    shapes: [{capsule: {radius: 0.005, length: 0.09}, pose: {rpy: [1.5707963, 0, 0]}}]  # ODE: capsules meet thin boxes reliably, cylinders do not
)"));
  // a bracket hung with its plate across the hook
  const std::uint32_t id =
      c.workpieces().create("bracket", Pose(Vec3(0.1, 0, 2 - 0.25 - 0.004), Quat::Identity()), "robot");
  const auto* w = c.workpieces().get(id);
  EXPECT_EQ(w->state, State::Frozen);
  EXPECT_EQ(c.world().get(w->support)->name(), "carrier/hook_1");
  EXPECT_EQ(w->body, kNoEntity);
  // it rides with the carrier
  const EntityId carrier = c.world().id_of("carrier");
  c.world().set_local_pose(carrier, Pose(Vec3(1, 0, 2), Quat::Identity()));
  c.run(0.5);
  EXPECT_NEAR(c.world().world_pose(w->skin).p.x(), 1.1, 1e-9);
  EXPECT_EQ(c.event_names("workpieces"), (std::vector<std::string>{"created", "frozen"}));
}

TEST(Workpieces, SettledWorkpiecesDoNotCreep) {
  // on a plane tilted by 10 degrees, where a body without static friction would slowly slide
  Cell c(scene_file(R"(
entities:
  - name: ramp
    pose: {xyz: [0, 0, 0.5], rpy: [0, 0.1745, 0]}
    shapes: [{box: [1, 1, 0.02]}]
    friction: 0.8
)"));
  const std::uint32_t a = c.workpieces().create("plate", Pose(Vec3(0, 0, 0.56), Quat::Identity()), "test");
  const std::uint32_t b = c.workpieces().create("bent_tube", Pose(Vec3(0.2, 0.2, 0.6), Quat::Identity()), "test");
  c.run(3.0);
  ASSERT_EQ(c.workpieces().get(a)->state, State::Frozen);
  ASSERT_EQ(c.workpieces().get(b)->state, State::Frozen);
  const Pose pa = c.world().world_pose(c.workpieces().get(a)->skin),
             pb = c.world().world_pose(c.workpieces().get(b)->skin);
  c.run(60.0);
  EXPECT_EQ(c.world().world_pose(c.workpieces().get(a)->skin).p, pa.p);  // exactly: frozen, not merely slow
  EXPECT_EQ(c.world().world_pose(c.workpieces().get(a)->skin).q.coeffs(), pa.q.coeffs());
  EXPECT_EQ(c.world().world_pose(c.workpieces().get(b)->skin).p, pb.p);
}

TEST(Workpieces, TheyTurnWithTheTurntable) {
  Cell c(EMULATOR_MODELS_DIR "/cells/cnc_cell.yaml");
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < 3; ++i) {
    ids.push_back(c.workpieces().create(i == 1 ? "bent_tube" : "bracket",
                                        Pose(Vec3(0.33 + 0.03 * i, 0.02 * i, 0.75 + 0.05 * i), Quat::Identity()),
                                        "test"));
    c.run(1.0);
  }
  c.run(2.0);
  for (auto id : ids) {
    ASSERT_EQ(c.workpieces().get(id)->state, State::Frozen) << id;
    EXPECT_GT(c.world().world_pose(c.workpieces().get(id)->skin).p.x(), 0.2);
  }
  ASSERT_NE(c.emu->device("tt_1"), nullptr);
  // half a turn of the table (the device's /tt_1/rotate is ROS: the rostest drives that; here the
  // table entity is turned directly, which is all the workpieces can tell)
  const EntityId table = c.world().id_of("tt_1");
  for (int i = 0; i <= 314; ++i) {
    c.world().set_local_pose(table, Pose(Vec3(0, 0, 0.5), Quat(Eigen::AngleAxisd(M_PI * i / 314.0, Vec3::UnitZ()))));
    c.emu->step();
  }
  for (auto id : ids) {
    const auto* w = c.workpieces().get(id);
    EXPECT_EQ(w->state, State::Frozen);
    EXPECT_LT(c.world().world_pose(w->skin).p.x(), -0.2) << "workpiece " << id << " is in the robot-side box";
    EXPECT_EQ(c.world().get(w->support)->name().rfind("tt_1/box_a", 0), 0u);  // on box_a, or on a workpiece in it
  }
}

TEST(Workpieces, PoolGrowsOnDemandAndBadInputIsRefused) {
  Cell c(scene_file("entities:\n  - {name: floor, shapes: [{box: [4, 4, 0.1], pose: {xyz: [0, 0, -0.05]}}]}\n"));
  for (int i = 0; i < 6; ++i) c.workpieces().create("plate", Pose(Vec3(0.1 * i, 0, 0.3), Quat::Identity()), "test");
  EXPECT_EQ(c.workpieces().bodies("plate"), 6u);  // four in the pool, two more made
  c.run(3.0);
  EXPECT_EQ(c.workpieces().count(State::Frozen), 6u);
  EXPECT_THROW(c.workpieces().create("gear", Pose(), "test"), std::invalid_argument);
  EXPECT_THROW(c.workpieces().create("plate", Pose(Vec3(NAN, 0, 0), Quat::Identity()), "test"), std::invalid_argument);
  // the floor goes: what was frozen on it falls again
  c.world().remove(c.world().id_of("floor"));
  EXPECT_EQ(c.workpieces().count(State::Dynamic), 6u);
  c.run(0.5);
  EXPECT_LT(c.world().world_pose(c.workpieces().get(c.workpieces().ids()[0])->skin).p.z(), -0.5);
}

// Issue 15, item 4: a producer with its default clearance makes no workpiece inside another:
// while the first lies at the outlet, rate mode waits; with clearance 0 asked for explicitly,
// they are made where they are made.
TEST(Workpieces, AProducerMakesNoneInsideAnotherByDefault) {
  auto made = [](const std::string& clearance) {
    Cell c(
        scene_file("entities:\n  - {name: floor, shapes: [{box: [4, 4, 0.1], pose: {xyz: [0, 0, -0.05]}}]}\n"
                   "devices:\n  - {type: workpiece_producer, name: feed, pose: {xyz: [0, 0, 0.05]}, params: {type: "
                   "plate, rate: 5" +
                   clearance + "}}\n"));
    c.run(3.0);  // 15 due; the first lands at once at the outlet and stays there
    return c.workpieces().ids().size();
  };
  EXPECT_EQ(made(""), 1u);
  EXPECT_EQ(made(", clearance: -1"), 1u);
  EXPECT_GE(made(", clearance: 0"), 10u);  // asked for: one inside the other
}

// Issue 15, item 5: with max_bodies reached, a new workpiece waits for a body (a state and an
// event), gets one as soon as one is freed, and none is lost: more workpieces than bodies at once.
TEST(Workpieces, ALimitedBodyPoolMakesWorkpiecesWaitAndLosesNone) {
  Cell c("include: [" EMULATOR_MODELS_DIR
         "/workpieces/types.yaml]\nscene: {max_bodies: 2}\n"
         "entities:\n  - {name: floor, shapes: [{box: [4, 4, 0.1], pose: {xyz: [0, 0, -0.05]}}]}\n");
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < 7; ++i)
    ids.push_back(c.workpieces().create("plate", Pose(Vec3(0.3 * i - 1, 0, 0.2), Quat::Identity()), "test"));
  EXPECT_EQ(c.workpieces().bodies("plate"), 2u);  // no more than the limit
  EXPECT_EQ(c.workpieces().count(State::Dynamic), 2u);
  EXPECT_EQ(c.workpieces().count(State::Waiting), 5u);
  size_t most_dynamic = 0;
  for (int f = 0; f < 1000 && c.workpieces().count(State::Frozen) < 7; ++f) {
    c.emu->step();
    most_dynamic = std::max(most_dynamic, c.workpieces().count(State::Dynamic));
    ASSERT_LE(c.workpieces().bodies("plate"), 2u) << f;
  }
  EXPECT_LE(most_dynamic, 2u);
  EXPECT_EQ(c.workpieces().count(State::Frozen), 7u);  // every one got a body in turn, fell and settled
  EXPECT_EQ(c.workpieces().ids().size(), 7u);
  for (auto id : ids) {
    const Vec3 p = c.world().world_pose(c.workpieces().get(id)->skin).p;
    EXPECT_LT(p.z(), 0.1) << id;  // on the floor, not left hanging where it was made
  }
  const std::string log = c.events_text();
  EXPECT_NE(log.find("\"event\":\"waiting\""), std::string::npos) << "the wait is an event";
}
