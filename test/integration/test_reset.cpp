// The emulator's reset: a world stepped, reset and stepped again repeats its first run, event for
// event and pose for pose, on every shipped scene (every shipped device type is in one), as the
// issue asks of a test suite that reruns scenarios against one emulator.
#include <gtest/gtest.h>

#include <map>
#include <regex>

#include "plant.hpp"

namespace {

using emu::testing::Plant;

// Where every entity is, by name (runtime entities get new ids after a reset, not new names).
std::map<std::string, emu::Pose> poses(const emu::World& w) {
  std::map<std::string, emu::Pose> m;
  w.for_each([&](const emu::Entity& e) { m[e.name()] = e.world; });
  return m;
}

std::map<std::string, std::string> diagnostics(emu::Emulator& emu) {
  std::map<std::string, std::string> m;
  for (const auto& d : emu.device_infos()) {
    std::string all = d.faulted ? "faulted " + d.fault : "ok";
    for (const auto& [k, v] : d.values) all += " " + k + "=" + v;
    m[d.name] = all;
  }
  return m;
}

void expect_same_poses(const std::map<std::string, emu::Pose>& a, const std::map<std::string, emu::Pose>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, p] : a) {
    auto f = b.find(name);
    ASSERT_NE(f, b.end()) << name << " is missing after the reset";
    // bit for bit: the same inputs give the same physics
    EXPECT_EQ(p.p, f->second.p) << name;
    EXPECT_EQ(p.q.coeffs(), f->second.q.coeffs()) << name;
  }
}

// The events of one frame of a run, but the reset's own (stamped with the last frame before it);
// a picture's file is named by its frame, which is a time stamp, so that part is left out.
std::vector<std::string> events_of(Plant& plant, std::uint64_t frame) {
  static const std::regex frame_in_file("_[0-9]{6}\\.ppm");
  std::vector<std::string> v;
  for (auto& e : plant.events_of_frame(frame))
    if (e.rfind("\"device\":\"emulator\",\"event\":\"reset\"", 0) != 0)
      v.push_back(std::regex_replace(e, frame_in_file, "_FRAME.ppm"));
  return v;
}

}  // namespace

TEST(Reset, EveryShippedSceneRepeatsItsFirstRun) {
  for (const char* scene : emu::testing::kShippedScenes) {
    SCOPED_TRACE(scene);
    Plant plant(std::string(EMULATOR_MODELS_DIR) + "/" + scene);
    const auto start_poses = poses(plant.world());
    const auto start_diag = diagnostics(*plant.emu);
    const int frames = int(3.0 * plant.emu->scene().settings.frame_rate);
    std::vector<std::map<std::string, emu::Pose>> first;  // after each frame
    for (int i = 0; i < frames; ++i) {
      plant.emu->step();
      first.push_back(poses(plant.world()));
    }
    const std::uint64_t at = plant.emu->frame();
    plant.emu->reset();
    EXPECT_EQ(plant.emu->run_time(), 0.0);
    expect_same_poses(start_poses, poses(plant.world()));
    EXPECT_EQ(start_diag, diagnostics(*plant.emu));
    for (int i = 0; i < frames; ++i) {
      plant.emu->step();
      SCOPED_TRACE("frame " + std::to_string(i + 1) + " of the run");
      expect_same_poses(first[i], poses(plant.world()));
      if (::testing::Test::HasFailure()) break;
    }
    for (int k = 1; k <= frames; ++k) {
      ASSERT_EQ(events_of(plant, k), events_of(plant, at + k)) << "frame " << k << " of the run";
    }
    for (const auto& d : plant.emu->device_infos()) EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
  }
}

TEST(Reset, OneDeviceGoesBackAndTheRestRunsOn) {
  Plant plant(R"(
scene: {name: one_device, frame_rate: 100, substeps: 2}
devices:
  - type: agv
    name: agv_1
    pose: {xyz: [0, 0, 0]}
    params: {behaviour: circle, ros: false}
  - type: agv
    name: agv_2
    pose: {xyz: [10, 0, 0]}
    params: {behaviour: circle, ros: false}
)");
  plant.run(2.0);
  const emu::Vec3 other = plant.at("agv_2");
  ASSERT_GT(plant.at("agv_1").norm(), 0.2);
  ASSERT_EQ(plant.emu->inject_fault("agv_1", "localizer_offset", 0, ""), "");
  EXPECT_EQ(plant.emu->reset_device("agv_1"), "");
  EXPECT_EQ(plant.at("agv_1"), emu::Vec3(0, 0, 0));  // back where the scene put it
  EXPECT_EQ(plant.at("agv_2"), other);               // the rest as it was
  bool still = false;                                // its fault stays
  for (const auto& d : plant.emu->device_infos()) still |= d.name == "agv_1" && d.faults.size() == 1;
  EXPECT_TRUE(still);
  plant.run(0.5);
  EXPECT_GT(plant.at("agv_1").norm(), 0.01);
  EXPECT_NE(plant.emu->reset_device("ghost").find("no device 'ghost'"), std::string::npos);
}
