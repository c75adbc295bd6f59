// A laser scanner as a device: mounted on an AGV, its frame rides with it, it scans at its
// device rate, sees past its own vehicle, and refuses a scene that makes no sense.
#include <gtest/gtest.h>

#include "plant.hpp"

namespace {

using emu::testing::Plant;

const char* const kLaserScene = R"(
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

}  // namespace

TEST(LaserScanner, RidesOnItsAgvAndScansAtItsRate) {
  Plant plant(kLaserScene);
  const emu::Vec3 start = plant.at("lidar");
  plant.run(2.0);
  EXPECT_EQ(plant.diagnostic("lidar", "scans"), "20");  // 10 Hz for 2 s
  EXPECT_GT((plant.at("lidar") - start).norm(), 0.05);  // the frame moved with the AGV
  for (const auto& d : plant.emu->device_infos()) EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
}

TEST(LaserScanner, ScannersOutOfPhaseScanInTheirOwnFrames) {
  // a second scanner at the same rate, half a period later: 10 scans in the first second for
  // the first (0.1 .. 1.0 s), 9 for the second (0.15 .. 0.95 s), never in the same frame
  std::string s = kLaserScene;
  s += R"(  - type: laser_scanner
    name: lidar_late
    pose: {xyz: [-0.3, 0, 0.2], rpy: [0, 0, 3.14159]}
    rate: 10
    phase: 0.05
    params: {mount: agv_1, beams: 181, fov: 3.14159}
)";
  Plant plant(s);
  plant.run(1.0);
  EXPECT_EQ(plant.diagnostic("lidar", "scans"), "10");
  EXPECT_EQ(plant.diagnostic("lidar_late", "scans"), "9");
  plant.emu->reset();  // and after a reset, the same again
  plant.run(1.0);
  EXPECT_EQ(plant.diagnostic("lidar", "scans"), "10");
  EXPECT_EQ(plant.diagnostic("lidar_late", "scans"), "9");
}

TEST(LaserScanner, ASceneThatMakesNoSenseIsRefusedWithTheLine) {
  std::string bad = kLaserScene;
  bad.replace(bad.find("fov: 3.14159"), 12, "fov: 3.14159, range_min: 30");
  try {
    Plant plant(bad);
    FAIL() << "range_min above range_max was taken";
  } catch (const emu::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("parameter 'range_min': must be below range_max"), std::string::npos)
        << e.what();
  }
}

namespace {

// An AGV circling (2 m radius, 0.5 m/s) with a pillar on its circle, a quarter turn ahead.
std::string circling(bool fields) {
  std::string s = R"(
scene: {name: fields, frame_rate: 100, substeps: 2}
entities:
  - {name: floor, shapes: [{box: [20, 20, 0.1]}], pose: {xyz: [0, 0, -0.05]}}
  - {name: pillar, shapes: [{cylinder: {radius: 0.15, length: 1}}], pose: {xyz: [2, 2, 0.5]}}
devices:
  - type: agv
    name: agv_1
    params: {behaviour: circle, ros: false}
)";
  if (fields)
    s += R"(  - type: laser_scanner
    name: safety_scanner
    pose: {xyz: [0.45, 0, 0.2]}
    rate: 20
    params: {guards: agv_1, protective_field: [0.5, 0.7], warning_field: [1.2, 0.8], warning_speed: 0.2}
)";
  return s;
}

}  // namespace

TEST(LaserScanner, ItsFieldsStopAnAgvBeforeAPillarAndLetItGoOnWhenClear) {
  {
    Plant control(circling(false));  // without them it runs into the pillar
    control.run(8);
    EXPECT_NE(control.events_text().find(R"("event":"bumper","value":true)"), std::string::npos);
  }
  Plant plant(circling(true));
  plant.run(8);
  const std::string log = plant.events_text();
  EXPECT_EQ(log.find(R"("event":"bumper","value":true)"), std::string::npos) << "it touched the pillar";
  const auto warning = log.find(R"("event":"safety","state":"warning")");
  const auto protective = log.find(R"("event":"safety","state":"protective")");
  ASSERT_NE(warning, std::string::npos);
  ASSERT_NE(protective, std::string::npos);
  EXPECT_LT(warning, protective);  // slowed first, then stopped
  std::string why;
  emu::IoPort* speed = plant.emu->io_port("agv_1", "speed_actual", why);
  ASSERT_TRUE(speed) << why;
  EXPECT_EQ(speed->read(), 0.0);
  const emu::Vec3 stopped = plant.at("agv_1");
  EXPECT_GT((stopped - emu::Vec3(2, 2, stopped.z())).norm(), 0.45 + 0.15);  // its nose short of the pillar
  // the pillar goes: the field clears and the AGV drives on by itself
  plant.world().remove(plant.world().id_of("pillar"));
  plant.run(2);
  EXPECT_NE(plant.events_text().find(R"("event":"safety","state":"clear","was":"protective")"), std::string::npos);
  EXPECT_GT((plant.at("agv_1") - stopped).norm(), 0.2);
}
