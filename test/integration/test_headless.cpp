// A world stepped headless (no ROS), with the real plugins: the C++ presence_sensor and the
// Python entity_spawner of the example scene, asserted frame by frame.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "plant.hpp"

using namespace emu;
namespace fs = std::filesystem;

using emu::testing::Plant;

TEST(Headless, ExampleSceneFrameByFrame) {
  Plant p(EMULATOR_MODELS_DIR "/example.yaml");
  World& w = p.world();
  ASSERT_EQ(p.emu->device_count(), 3u);

  // Frame 1: the Python spawner makes its first box at its pose, 1 m up.
  p.emu->step();
  EXPECT_EQ(
      p.events_of_frame(1),
      (std::vector<std::string>{
          R"("device":"dropper","event":"spawned","entity":"dropper_1","shape":"box","body":"dynamic","xyz":[0.0,0.0,1.0],"frame":"world"})"}));
  const Entity* box = w.find("dropper_1");
  ASSERT_NE(box, nullptr);
  EXPECT_EQ(box->spec.body, BodyType::Dynamic);
  EXPECT_EQ(box->spec.tags.at("spawned_by"), "dropper");

  // It falls, a little further every frame, until the C++ presence sensor sees it in the bin.
  double z = w.world_pose(box->id).p.z();
  std::uint64_t seen = 0;
  while (p.emu->frame() < 100 && !seen) {
    p.emu->step();
    double nz = w.world_pose(box->id).p.z();
    EXPECT_LT(nz, z) << "frame " << p.emu->frame();
    z = nz;
    for (const auto& e : p.events_of_frame(p.emu->frame()))
      if (e.find("\"presence\",\"value\":true") != std::string::npos) seen = p.emu->frame();
  }
  // Free fall from z 1.0 to the top of the volume (0.22): t = sqrt(2 * 0.78 / g) = 0.40 s.
  ASSERT_GT(seen, 0u);
  EXPECT_NEAR(seen / 100.0, 0.40, 0.03);
  EXPECT_EQ(p.events_of_frame(seen),
            (std::vector<std::string>{
                R"("device":"bin_sensor","event":"presence","value":true,"count":1,"entity":"dropper_1"})"}));

  // It settles on the bin's bottom plate (top at z 0.02; the box is 0.06 high).
  while (p.emu->frame() < 150) p.emu->step();
  EXPECT_NEAR(w.world_pose(box->id).p.z(), 0.02 + 0.03, 0.01);
  EXPECT_LT(w.world_pose(box->id).p.head<2>().norm(), 0.2);

  // Frame 151: its lifetime (1.5 s) is over; removal and the sensor's "false" in the same frame.
  p.emu->step();
  EXPECT_EQ(p.events_of_frame(151),
            (std::vector<std::string>{
                R"("device":"dropper","event":"removed","entity":"dropper_1","reason":"lifetime"})",
                R"("device":"bin_sensor","event":"presence","value":false,"count":0,"entity":"dropper_1"})"}));
  EXPECT_EQ(w.find("dropper_1"), nullptr);

  // Frame 201: the next one (rate 0.5 / s).
  while (p.emu->frame() < 201) p.emu->step();
  ASSERT_EQ(p.events_of_frame(201).size(), 1u);
  EXPECT_NE(w.find("dropper_2"), nullptr);
}

TEST(Headless, BrokenPythonDevicesFailAlone) {
  fs::path dir = fs::temp_directory_path() / ("emu_pydev_" + std::to_string(::getpid()));
  fs::create_directories(dir / "typo_device");
  fs::create_directories(dir / "flaky_device");
  std::ofstream(dir / "typo_device" / "__init__.py") << "from emulator import Device\nclass Typo(Device)\n    pass\n";
  std::ofstream(dir / "flaky_device" / "__init__.py") << R"(from emulator import Device, Param
class Flaky(Device):
    """raises in its third frame"""
    PARAMS = [Param("when", int, 3, "frame of the failure")]
    def configure(self, ctx):
        self.ctx = ctx
    def pre_step(self, info):
        if info.frame == self.ctx.params["when"]:
            raise RuntimeError("sensor cable cut")
        self.ctx.event("tick", frame=info.frame)
)";
  fs::path scene = dir / "scene.yaml";
  std::ofstream(scene) << "devices:\n  - {type: flaky_device, name: flaky}\n  - {type: presence_sensor, name: gate}\n";
  {
    Plant p(scene.string(), {dir.string()});
    // the module with a syntax error is reported with its file and line, the others load
    auto failures = p.registry.failures();
    auto f = failures.find((dir / "typo_device" / "__init__.py").string());
    ASSERT_NE(f, failures.end());
    EXPECT_NE(f->second.find("__init__.py:2: SyntaxError"), std::string::npos) << f->second;
    ASSERT_NE(p.registry.find("flaky_device"), nullptr);
    EXPECT_EQ(p.registry.find("flaky_device")->doc, "raises in its third frame");
    ASSERT_NE(p.registry.find("entity_spawner"), nullptr);
    for (int i = 0; i < 6; ++i) p.emu->step();
    auto infos = p.emu->device_infos();
    ASSERT_EQ(infos.size(), 2u);
    EXPECT_TRUE(infos[0].faulted);
    EXPECT_NE(infos[0].fault.find("RuntimeError: sensor cable cut"), std::string::npos) << infos[0].fault;
    EXPECT_FALSE(infos[1].faulted);
    EXPECT_EQ(p.events_of_frame(2), (std::vector<std::string>{R"("device":"flaky","event":"tick","frame":2})"}));
    auto f3 = p.events_of_frame(3);
    ASSERT_EQ(f3.size(), 1u);
    EXPECT_NE(f3[0].find(R"("device":"flaky","event":"device_fault","hook":"pre_step")"), std::string::npos);
    EXPECT_TRUE(p.events_of_frame(4).empty());  // never called again
    EXPECT_EQ(p.emu->frame(), 6u);              // and the plant ran on
  }
  fs::remove_all(dir);
}

// Issue 15, item 6: material-selective sensing. Three boxes drop through three sensors: one counts
// whatever carries a `material` tag, one only `material=steel`, one everything.
TEST(Headless, FilterTagSensesByTagAndByValue) {
  Plant p(
      "entities:\n"
      "  - {name: floor, shapes: [{box: [4, 4, 0.1], pose: {xyz: [0, 0, -0.05]}}]}\n"
      "  - {name: steel, body: dynamic, pose: {xyz: [0, 0, 0.3]}, shapes: [{box: [0.05, 0.05, 0.05]}], tags: "
      "{material: steel}}\n"
      "  - {name: plastic, body: dynamic, pose: {xyz: [0.2, 0, 0.3]}, shapes: [{box: [0.05, 0.05, 0.05]}], tags: "
      "{material: plastic}}\n"
      "  - {name: plain, body: dynamic, pose: {xyz: [0.4, 0, 0.3]}, shapes: [{box: [0.05, 0.05, 0.05]}]}\n"
      "devices:\n"
      "  - {type: presence_sensor, name: any_material, pose: {xyz: [0.2, 0, 0.05]}, params: {size: [1, 0.3, 0.1], "
      "filter_tag: material}}\n"
      "  - {type: presence_sensor, name: steel_only, pose: {xyz: [0.2, 0, 0.05]}, params: {size: [1, 0.3, 0.1], "
      "filter_tag: material=steel}}\n"
      "  - {type: presence_sensor, name: all, pose: {xyz: [0.2, 0, 0.05]}, params: {size: [1, 0.3, 0.1]}}\n");
  p.run(1.0);
  auto occupants = [&](const std::string& sensor) {
    DiagnosticValues v;
    for (const auto& d : p.emu->device_infos())
      if (d.name == sensor)
        for (const auto& [k, val] : d.values)
          if (k == "occupants") return val;
    return std::string("?");
  };
  EXPECT_EQ(occupants("any_material"), "plastic steel");
  EXPECT_EQ(occupants("steel_only"), "steel");
  EXPECT_EQ(occupants("all"), "plain plastic steel");
}

TEST(Headless, ASceneCollisionGroupNeverMeetsItself) {
  // Two crates dropped on one floor: the one of the floor's group falls through it, the other
  // rests on it. The key reaches the world from the scene file.
  Plant plant(R"(scene: {frame_rate: 100}
entities:
  - {name: floor, collision_group: fixture, shapes: [{box: [2, 2, 0.1]}], pose: [0, 0, -0.05]}
  - {name: through, body: dynamic, mass: 1, collision_group: fixture, shapes: [{box: [0.2, 0.2, 0.2]}], pose: [-0.5, 0, 0.3]}
  - {name: resting, body: dynamic, mass: 1, shapes: [{box: [0.2, 0.2, 0.2]}], pose: [0.5, 0, 0.3]}
)");
  plant.run(1.0);
  EXPECT_LT(plant.at("through").z(), -1.0);
  EXPECT_NEAR(plant.at("resting").z(), 0.1, 0.01);
}
