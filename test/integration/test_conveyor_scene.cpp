// The conveyor plugin loaded from a scene and stepped headless: trolley entities ride the track,
// carriers and hooks ride the trolleys, and scene errors name file, line, device and key.
#include <gtest/gtest.h>

#include "plant.hpp"

using namespace emu;

using emu::testing::Plant;

namespace {
// The error that configuring `yaml` gives, with the scene file's path written as s.yaml.
std::string configure_error(const std::string& yaml) {
  try {
    Plant p(yaml + "\n");
  } catch (const ConfigError& e) {
    std::string msg = e.what();
    auto colon = msg.find(".yaml:");
    auto slash = msg.rfind('/', colon);
    if (colon != std::string::npos && slash != std::string::npos) msg.replace(0, colon + 5, "s.yaml");
    return msg;
  }
  return "";
}
}  // namespace

TEST(ConveyorScene, TrolleysCarriersAndHooksRideTheTrack) {
  Plant p(EMULATOR_MODELS_DIR "/conveyor/pnf_two_trolleys.yaml");
  World& w = p.world();
  const Entity* t1 = w.find("pnf/t1");
  ASSERT_NE(t1, nullptr);
  ASSERT_NE(w.find("pnf/t1/carrier"), nullptr);
  ASSERT_NE(w.find("pnf/t1/carrier/hook_2"), nullptr);
  // the loop starts at (5, 0, 3) heading +x: t1's centre is 5.75 m along, so at x = 10.75 ... but
  // the corner is rounded: check it is on the loop's plane and moves along x first
  EXPECT_NEAR(w.world_pose(t1->id).p.z(), 3.0, 1e-9);
  Vec3 before = w.world_pose(t1->id).p;
  p.run(1.0);  // 1 s at 0.5 m/s
  Vec3 after = w.world_pose(t1->id).p;
  EXPECT_NEAR((after - before).norm(), 0.5, 0.01);
  // the hook hangs 0.5 + 0.3 m below the trolley, and follows it
  const Pose hook = w.world_pose(w.id_of("pnf/t1/carrier/hook_1"));
  EXPECT_NEAR(hook.p.z(), 3.0 - 0.8, 1e-9);
  EXPECT_NEAR((hook.p - after).head<2>().norm(), 0.12, 1e-6);
}

TEST(ConveyorScene, ErrorsNameTheLineDeviceAndKey) {
  const std::string head =
      "devices:\n  - type: pnf_chain\n    name: pnf\n    params:\n      track:\n        segments:\n";
  EXPECT_EQ(configure_error(head + "          - {name: a, points: [[0, 0, 0], [1, 0, 0]]}\n"),
            "s.yaml:7: device 'pnf': track: segment 'a' needs next (or closed: true)");
  EXPECT_EQ(configure_error(head + "          - {name: a, points: [[0, 0, 0], [1, 0, 0]], next: [b]}\n"),
            "s.yaml:7: device 'pnf': track: no segment 'b'");
  std::string loop = head + "          - {name: loop, closed: true, points: [[0, 0, 0], [4, 0, 0], [4, 2, 0]]}\n";
  EXPECT_NE(
      configure_error(loop + "      trolleys: [{name: a, at: 2.0}, {name: b, at: 1.8}]\n").find("overlaps trolley 'a'"),
      std::string::npos);
  EXPECT_EQ(configure_error(loop + "  - {type: pnf_stop, name: s1, params: {chain: pnc, at: 1}}\n"),
            "s.yaml:8: device 's1': parameter 'chain': no pnf_chain named 'pnc' in this scene");
  EXPECT_EQ(configure_error(loop + "  - {type: pnf_stop, name: s1, params: {chain: pnf, at: 1, sensor: nope}}\n"),
            "s.yaml:8: device 's1': parameter 'sensor': no pnf_presence_sensor named 'nope' in this scene");
  EXPECT_NE(configure_error(loop + "  - {type: pnf_stop, name: s1, params: {chain: pnf, at: 99}}\n")
                .find("is off segment 'loop'"),
            std::string::npos);
  EXPECT_EQ(configure_error(loop + "  - {type: pnf_diverter, name: d, params: {chain: pnf, segment: loop}}\n"),
            "s.yaml:8: device 'd': diverter 'd': segment 'loop' is not a switch (it needs two successors)");
  EXPECT_EQ(configure_error(loop + "      speed: -1\n"),
            "s.yaml:8: device 'pnf': parameter 'speed': must be in [0, 10], not -1");
}
