// The agv plugin from a scene, stepped headless: internal behaviour, the bumper, docking.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "emulator/emulator.hpp"
#include "emulator/plugin_loader.hpp"

using namespace emu;
namespace fs = std::filesystem;

namespace {
struct Floor {
  DeviceRegistry reg;
  std::unique_ptr<Emulator> emu;
  fs::path dir;
  explicit Floor(const std::string& devices_and_more) {
    dir = fs::temp_directory_path() / ("emu_agv_" + std::to_string(::getpid()) + "_" + std::to_string(n()++));
    fs::create_directories(dir);
    std::ofstream(dir / "s.yaml") << "entities:\n  - {name: floor, shapes: [{box: [20, 20, 0.1], pose: {xyz: [0, 0, -0.05]}}]}\n"
                                   << devices_and_more;
    load_native_plugins(reg, {EMULATOR_PLUGIN_BUILD_DIR});
    EmulatorOptions o;
    o.out_dir = (dir / "out").string();
    emu = std::make_unique<Emulator>(load_scene((dir / "s.yaml").string()), reg, o);
    emu->configure();
  }
  ~Floor() {
    emu.reset();
    fs::remove_all(dir);
  }
  static int& n() { static int k = 0; return k; }
  void run(double s) {
    for (int i = 0; i < int(s * 100 + 0.5); ++i) emu->step();
  }
  Vec3 at(const std::string& e) { return emu->world().world_pose(emu->world().id_of(e)).p; }
  std::string events() {
    emu->events().flush();
    std::ifstream f(dir / "out" / "events.jsonl");
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
};
}  // namespace

TEST(AgvScene, InternalBehaviourDrivesWithoutRos) {
  Floor f("devices:\n  - {type: agv, name: agv_1, pose: {xyz: [0, 0, 0]}, params: {behaviour: circle, ros: false}}\n");
  f.run(2.0);
  const Vec3 p = f.at("agv_1");
  EXPECT_GT(p.head<2>().norm(), 0.4);  // it moved
  EXPECT_NEAR(p.z(), 0.0, 1e-12);       // on the floor plane
}

TEST(AgvScene, TheBumperStopsItAgainstAnObstacle) {
  Floor f(R"(  - {name: wall, shapes: [{box: [0.2, 4, 1]}], pose: {xyz: [1.5, 0, 0.5]}}
devices:
  - {type: agv, name: agv_1, params: {behaviour: circle, behaviour_speed: 0.6, ros: false}}
)");
  f.run(4.0);
  const std::string ev = f.events();
  ASSERT_NE(ev.find(R"("device":"agv_1","event":"bumper","value":true,"with":"wall")"), std::string::npos) << ev;
  // held while pressed: it stands where the bumper met the wall
  const Vec3 p = f.at("agv_1");
  f.run(1.0);
  EXPECT_EQ(f.at("agv_1"), p);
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
    EXPECT_NE(std::string(e.what()).find("device 'a': drive must be omni or differential, not 'tracked'"), std::string::npos) << e.what();
  }
}
