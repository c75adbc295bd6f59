// The agv plugin from a scene, stepped headless: internal behaviour, the bumper, docking.
#include <gtest/gtest.h>

#include "plant.hpp"

using namespace emu;

namespace {
const std::string kFloor = "entities:\n  - {name: floor, shapes: [{box: [20, 20, 0.1], pose: {xyz: [0, 0, -0.05]}}]}\n";
struct Floor : emu::testing::Plant {
  explicit Floor(const std::string& more) : Plant(kFloor + more) {}
  std::string events() { return events_text(); }
};
}  // namespace

TEST(AgvScene, InternalBehaviourDrivesWithoutRos) {
  Floor f("devices:\n  - {type: agv, name: agv_1, pose: {xyz: [0, 0, 0]}, params: {behaviour: circle, ros: false}}\n");
  f.run(2.0);
  const Vec3 p = f.at("agv_1");
  EXPECT_GT(p.head<2>().norm(), 0.4);  // it moved
  EXPECT_NEAR(p.z(), 0.0, 1e-12);      // on the floor plane
}

TEST(AgvScene, AnInternalBehaviourBacksAwayFromWhatItBumped) {
  // (an AGV under a controller is held while its bumper is pressed: agv.test, through cmd_vel)
  Floor f(R"(  - {name: wall, shapes: [{box: [0.2, 4, 1]}], pose: {xyz: [1.5, 0, 0.5]}}
devices:
  - {type: agv, name: agv_1, params: {behaviour: circle, behaviour_speed: 0.6, ros: false}}
)");
  std::string ev;
  for (int i = 0; i < 400 && ev.find(R"("event":"bumper","value":true,"with":"wall")") == std::string::npos; ++i) {
    f.emu->step();
    ev = f.events();
  }
  ASSERT_NE(ev.find(R"("device":"agv_1","event":"bumper","value":true,"with":"wall")"), std::string::npos) << ev;
  const Vec3 p = f.at("agv_1");
  f.run(1.0);
  // it went back from the wall (which is ahead of it, at +x) and its bumper let go
  EXPECT_LT(f.at("agv_1").x(), p.x() - 0.05);
  EXPECT_NE(f.events().find(R"("device":"agv_1","event":"bumper","value":false,"with":"wall")"), std::string::npos);
}

TEST(AgvScene, TheTopPlateCarriesItsLoadUntilACollisionShakesItOff) {
  Floor f(R"(  - {name: wall, shapes: [{box: [0.2, 4, 1]}], pose: {xyz: [1.5, 0, 0.5]}}
include: [)" EMULATOR_MODELS_DIR R"(/workpieces/types.yaml]
devices:
  - {type: agv, name: agv_1, params: {behaviour: circle, behaviour_speed: 0.6, ros: false}}
)");
  // a plate laid on the AGV's top plate (0.01 + 0.3 high): released in collision, frozen onto it
  const std::uint32_t id = f.workpieces().create("plate", Pose(Vec3(0, 0, 0.31 + 0.0014), Quat::Identity()), "robot");
  ASSERT_EQ(f.workpieces().get(id)->state, WorkpieceManager::State::Frozen);
  EXPECT_EQ(f.workpieces().get(id)->support, f.world().id_of("agv_1"));
  f.run(1.0);
  // it rode along, exactly where it lay on the plate
  const Pose agv = f.world().world_pose(f.world().id_of("agv_1"));
  const Pose wp = f.world().world_pose(f.workpieces().get(id)->skin);
  EXPECT_GT(agv.p.head<2>().norm(), 0.2);
  EXPECT_NEAR((agv.inverse() * wp).p.head<2>().norm(), 0, 1e-9);
  // the AGV hits the wall: the load comes loose
  f.run(3.0);
  const std::string ev = f.events_text();
  ASSERT_NE(ev.find(R"("device":"agv_1","event":"load_loosened")"), std::string::npos) << ev;
}

TEST(AgvScene, DockedNamesTheRegionWhenAtRestInside) {
  Floor f(R"(regions:
  - {name: buffer_1, pose: {xyz: [2, 1, 0], rpy: [0, 0, 1.5707963]}, size: [1, 0.7, 0.01]}
  - {name: task_1, pose: {xyz: [5, 1, 0]}, size: [1, 0.7, 0.01]}
devices:
  - {type: agv, name: agv_1, pose: {xyz: [2.01, 0.99, 0], rpy: [0, 0, -1.5707963]}, params: {ros: false}}
  - {type: agv, name: agv_2, pose: {xyz: [5.2, 1, 0]}, params: {ros: false}}
)");
  f.run(0.1);
  const std::string ev = f.events();
  // within tolerance and turned either way round: docked; 0.2 m off: not
  EXPECT_NE(ev.find(R"("device":"agv_1","event":"docked","region":"buffer_1")"), std::string::npos) << ev;
  EXPECT_EQ(ev.find(R"("device":"agv_2","event":"docked")"), std::string::npos) << ev;
}

TEST(AgvScene, BadParametersAreNamed) {
  try {
    Floor f("devices:\n  - {type: agv, name: a, params: {drive: tracked}}\n");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(
        std::string(e.what()).find("device 'a': parameter 'drive': must be one of omni, differential, not 'tracked'"),
        std::string::npos)
        << e.what();
  }
}
