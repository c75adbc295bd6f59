// The AGV tracker as a device in a world stepped headless: it sees the AGVs in its view, loses
// the one out of view and the one under a roof, at its rate; a scene naming what is no AGV, or
// declaring the tracker before its AGVs, is refused with the line.
#include <gtest/gtest.h>

#include "plant.hpp"

namespace {

using emu::testing::Plant;

// A camera 5 m up over the origin, seeing 2 m either way at the AGVs' tops (0.31 m).
const char* const kTrackerScene = R"(
scene: {name: tracked, frame_rate: 100, substeps: 1}
entities:
  - {name: floor, shapes: [{box: [30, 30, 0.1]}], pose: {xyz: [0, 0, -0.05]}}
  - {name: roof, shapes: [{box: [1.5, 1.5, 0.05]}], pose: {xyz: [-1.2, 1.2, 1.5]}}
devices:
  - {type: agv, name: seen, pose: {xyz: [0.5, -0.5, 0]}, params: {behaviour: circle, behaviour_speed: 0.2, ros: false}}
  - {type: agv, name: far, pose: {xyz: [8, 0, 0]}, params: {ros: false}}
  - {type: agv, name: covered, pose: {xyz: [-1.2, 1.2, 0]}, params: {ros: false}}
  - type: agv_tracker
    name: ceiling_camera
    pose: {xyz: [0, 0, 5]}
    rate: 10
    params: {fov: [0.8, 0.8], latency: 0.2}
)";

}  // namespace

TEST(AgvTracker, SeesWhatIsInViewAndNotHiddenAtItsRate) {
  Plant plant(kTrackerScene);
  plant.run(2.0);
  // 20 pictures: the circling AGV in each, the far one out of view, the covered one hidden
  EXPECT_EQ(plant.diagnostic("ceiling_camera", "pictures"), "20");
  EXPECT_EQ(plant.diagnostic("ceiling_camera", "sighted"), "20");
  EXPECT_EQ(plant.diagnostic("ceiling_camera", "out_of_view"), "20");
  EXPECT_EQ(plant.diagnostic("ceiling_camera", "hidden"), "20");
  for (const auto& d : plant.emu->device_infos()) EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
}

TEST(AgvTracker, AScenePointingAtNoAgvIsRefusedWithTheLine) {
  for (const auto& [edit, expected] : std::vector<std::pair<std::string, std::string>>{
           {"latency: 0.2, agvs: [seen, roof]", "no AGV 'roof'"},
           {"latency: 0.2, fov: [0.8]", "must be [across x, across y]"},
       }) {
    std::string bad = kTrackerScene;
    if (edit.find("fov") != std::string::npos)
      bad.replace(bad.find("fov: [0.8, 0.8], latency: 0.2"), 29, edit);
    else
      bad.replace(bad.find("latency: 0.2"), 12, edit);
    try {
      Plant plant(bad);
      FAIL() << edit << " was taken";
    } catch (const emu::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("scene.yaml:14: device 'ceiling_camera'"), std::string::npos) << e.what();
    }
  }
}
