// A laser scanner as a device: mounted on an AGV, its frame rides with it, it scans at its
// device rate, sees past its own vehicle, and refuses a scene that makes no sense.
#include <gtest/gtest.h>

#include "plant.hpp"

namespace {

using emu::testing::Plant;

const char* const kScene = R"(
scene: {name: lidar, frame_rate: 100, substeps: 2}
entities:
  - {name: floor, shapes: [{box: [20, 20, 0.1]}], pose: {xyz: [0, 0, -0.05]}}
  - {name: wall, shapes: [{box: [0.2, 10, 2]}], pose: {xyz: [6.1, 0, 1]}}
devices:
  - type: agv
    name: agv_1
    pose: {xyz: [0, 0, 0]}
    params: {behaviour: circle, ros: false}
  - type: laser_scanner
    name: lidar
    pose: {xyz: [0.3, 0, 0.2]}
    rate: 10
    params: {mount: agv_1, beams: 181, fov: 3.14159}
)";

std::string diagnostic(emu::Emulator& emu, const std::string& device, const std::string& key) {
  for (const auto& d : emu.device_infos())
    if (d.name == device)
      for (const auto& [k, v] : d.values)
        if (k == key) return v;
  return "";
}

}  // namespace

TEST(LaserScanner, RidesOnItsAgvAndScansAtItsRate) {
  Plant plant(kScene);
  const emu::Vec3 start = plant.at("lidar");
  plant.run(2.0);
  EXPECT_EQ(diagnostic(*plant.emu, "lidar", "scans"), "20");  // 10 Hz for 2 s
  EXPECT_GT((plant.at("lidar") - start).norm(), 0.05);        // the frame moved with the AGV
  for (const auto& d : plant.emu->device_infos()) EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
}

TEST(LaserScanner, ASceneThatMakesNoSenseIsRefusedWithTheLine) {
  std::string bad = kScene;
  bad.replace(bad.find("fov: 3.14159"), 12, "fov: 3.14159, range_min: 30");
  try {
    Plant plant(bad);
    FAIL() << "range_min above range_max was taken";
  } catch (const emu::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("parameter 'range_min': must be below range_max"), std::string::npos)
        << e.what();
  }
}
