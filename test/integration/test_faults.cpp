// Faults injected on purpose: declared per device type, refused when unknown or out of range,
// scheduled and random from the scene, and what each one does to its device.
#include <gtest/gtest.h>

#include <random>
#include <regex>

#include "plant.hpp"

namespace {

using emu::testing::Plant;

const char* const kLine = R"(
scene: {name: faults, frame_rate: 100, substeps: 2}
devices:
  - type: pnf_chain
    name: chain
    params:
      speed: 0.5
      dog_pitch: 0
      track: {segments: [{name: loop, points: [[0, 0, 1], [20, 0, 1], [20, 2, 1], [0, 2, 1]], closed: true}]}
      trolleys: [{name: t1, at: 2.0}]
  - type: pnf_presence_sensor
    name: line_eye
    params: {chain: chain, at: 4.0, length: 0.2}
  - type: presence_sensor
    name: eye
    pose: {xyz: [5, 5, 0]}
  - type: agv
    name: agv_1
    pose: {xyz: [0, 5, 0]}
    params: {behaviour: circle, ros: false}
)";

double trolley_x(Plant& plant) { return plant.at("chain/t1").x(); }

std::string fault_of(emu::Emulator& emu, const std::string& device) {
  for (const auto& d : emu.device_infos())
    if (d.name == device) return d.faults.empty() ? "" : d.faults.front();
  return "?";
}

}  // namespace

TEST(Faults, UnknownDevicesFaultsAndParamsAreRefusedWithTheReason) {
  Plant plant(kLine);
  auto& emu = *plant.emu;
  EXPECT_NE(emu.inject_fault("nobody", "stopped", 1, "").find("no device 'nobody'"), std::string::npos);
  const std::string no_fault = emu.inject_fault("chain", "melted", 1, "");
  EXPECT_NE(no_fault.find("has no fault 'melted'"), std::string::npos) << no_fault;
  EXPECT_NE(no_fault.find("its faults: stopped"), std::string::npos) << no_fault;
  EXPECT_NE(emu.inject_fault("chain", "stopped", -1, "").find("duration"), std::string::npos);
  EXPECT_NE(emu.inject_fault("chain", "stopped", 1e300, "").find("duration"), std::string::npos);
  EXPECT_NE(emu.inject_fault("chain", "stopped", std::nan(""), "").find("duration"), std::string::npos);
  const std::string bad_param = emu.inject_fault("agv_1", "localizer_offset", 0, R"({"dx": 1e9})");
  EXPECT_NE(bad_param.find("dx"), std::string::npos) << bad_param;
  EXPECT_NE(emu.inject_fault("agv_1", "localizer_offset", 0, R"({"spin": 1})").find("spin"), std::string::npos);
  EXPECT_NE(emu.inject_fault("agv_1", "localizer_offset", 0, "[1, 2]").find("JSON object"), std::string::npos);
  EXPECT_NE(emu.inject_fault("agv_1", "localizer_offset", 0, "{not json").find("params"), std::string::npos);
  EXPECT_EQ(emu.inject_fault("agv_1", "localizer_offset", 0, R"({"dx": 0.5, "dyaw": 0.1})"), "");
  EXPECT_NE(emu.inject_fault("agv_1", "localizer_offset", 0, "").find("already"), std::string::npos);
  EXPECT_NE(emu.clear_fault("agv_1", "drive_failure").find("does not suffer"), std::string::npos);
  EXPECT_EQ(emu.clear_fault("agv_1", ""), "");
  plant.run(0.1);
  for (const auto& d : emu.device_infos()) EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
}

TEST(Faults, AStoppedChainHoldsItsTrolleysForTheFaultsDuration) {
  Plant plant(kLine);
  plant.run(0.5);
  const double x0 = trolley_x(plant);
  ASSERT_EQ(plant.emu->inject_fault("chain", "stopped", 1.0, ""), "");
  EXPECT_EQ(fault_of(*plant.emu, "chain"), "stopped");
  plant.run(0.9);
  EXPECT_EQ(trolley_x(plant), x0);
  plant.run(0.2);  // over at 1.0 s
  EXPECT_EQ(fault_of(*plant.emu, "chain"), "");
  EXPECT_GT(trolley_x(plant), x0 + 0.02);
  const auto names = plant.event_names("chain");
  EXPECT_NE(std::find(names.begin(), names.end(), "fault_begin"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "fault_end"), names.end());
}

TEST(Faults, ADriveFailureHoldsTheAgvAndAStuckSensorLies) {
  Plant plant(kLine);
  plant.run(0.5);
  ASSERT_EQ(plant.emu->inject_fault("agv_1", "drive_failure", 0, ""), "");
  ASSERT_EQ(plant.emu->inject_fault("eye", "stuck_on", 0, ""), "");
  plant.run(0.05);  // the ramp down
  const emu::Vec3 held = plant.at("agv_1");
  plant.run(1.0);
  EXPECT_EQ(plant.at("agv_1"), held);
  bool present = false;
  for (const auto& d : plant.emu->device_infos())
    if (d.name == "eye")
      for (const auto& [k, v] : d.values) present |= k == "present" && v == "true";
  EXPECT_TRUE(present) << "nothing is there, and the stuck sensor says something is";
  ASSERT_EQ(plant.emu->clear_fault("agv_1", "drive_failure"), "");
  plant.run(0.5);
  EXPECT_GT((plant.at("agv_1") - held).norm(), 0.05);
}

TEST(Faults, AStuckLineSensorSaysNothingOfWhatPassesAndSpeaksAgainAfter) {
  Plant plant(kLine);
  plant.run(1.0);
  auto said = [&] {
    size_t n = 0;
    for (const auto& e : plant.event_names("line_eye")) n += e == "presence";
    return n;
  };
  const size_t before = said();
  ASSERT_EQ(plant.emu->inject_fault("line_eye", "stuck_off", 10.0, ""), "");
  plant.run(9.0);  // t1 passes the sensor (at 0.5 m/s, 2 m away) and goes on
  EXPECT_EQ(said(), before);
  ASSERT_EQ(plant.emu->clear_fault("line_eye", ""), "");
  plant.run(90.0);  // round the 44 m loop (88 s): past it again
  EXPECT_GE(said(), before + 2);
}

TEST(Faults, TheScenesScheduleAndRandomFaultsRepeatWithTheSeedAndAfterAReset) {
  const std::string scene = std::string(kLine) + R"(
faults:
  - {at: 0.5, device: chain, fault: stopped, duration: 0.25}
  - {device: eye, fault: dropout, mtbf: 0.4, mttr: 0.1}
)";
  auto begins = [](Plant& p, std::uint64_t from) {
    std::vector<std::string> v;
    const std::regex frame("\"frame\":([0-9]+)");
    for (const auto& l : p.events()) {
      std::smatch m;
      if (l.find("fault_") == std::string::npos || !std::regex_search(l, m, frame)) continue;
      const std::uint64_t f = std::stoull(m[1]);
      if (f > from) v.push_back(std::to_string(f - from) + " " + l.substr(l.find("\"device\"")));
    }
    return v;
  };
  Plant a(scene), b(scene);
  a.run(3);
  b.run(3);
  const auto first = begins(a, 0);
  EXPECT_EQ(first, begins(b, 0));
  EXPECT_GE(std::count_if(first.begin(), first.end(), [](auto& s) { return s.find("dropout") != s.npos; }), 4);
  auto stopped = std::find_if(first.begin(), first.end(), [](auto& s) { return s.find("\"stopped\"") != s.npos; });
  ASSERT_NE(stopped, first.end());
  EXPECT_EQ(stopped->substr(0, 3), "50 ");  // at 0.5 s
  const std::uint64_t at = a.emu->frame();
  a.emu->reset();
  a.run(3);
  auto again = begins(a, at);
  // the faults the reset ended come first, at the reset's frame (0 of the run)
  again.erase(std::remove_if(again.begin(), again.end(), [](auto& s) { return s.rfind("0 ", 0) == 0; }), again.end());
  EXPECT_EQ(first, again);
}

TEST(Faults, TheScenesFaultsAreCheckedWithTheirLine) {
  auto error_of = [](const std::string& faults) {
    try {
      Plant p(std::string(kLine) + "faults:\n" + faults);
    } catch (const emu::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("  - {at: 1, device: ghost, fault: stopped}\n").find("no device 'ghost'"), std::string::npos);
  EXPECT_NE(error_of("  - {at: 1, device: chain, fault: rusty}\n").find("no fault 'rusty'"), std::string::npos);
  EXPECT_NE(error_of("  - {at: 1, device: chain, fault: stopped, mtbf: 3}\n").find("either at"), std::string::npos);
  EXPECT_NE(error_of("  - {device: chain, fault: stopped, mtbf: 3}\n").find("mttr"), std::string::npos);
  EXPECT_NE(error_of("  - {at: -1, device: chain, fault: stopped}\n").find("fault.at"), std::string::npos);
  EXPECT_NE(error_of("  - {at: 1, device: agv_1, fault: localizer_offset, params: {dx: 1e6}}\n").find("dx"),
            std::string::npos);
  const std::string e = error_of("  - {at: 1, device: chain, fault: stopped, when: 3}\n");
  EXPECT_NE(e.find("scene.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'when'"), std::string::npos) << e;
}

// The fault face as a property: every declared fault of every device of every shipped scene,
// injected at a random time for a random duration, begins and ends (with events), never faults
// its device or another, and a reset in the middle of it all leaves no fault behind.
TEST(Faults, PropertyEveryDeclaredFaultBeginsAndEndsAndBreaksNothing) {
  std::mt19937_64 rng(20261218);
  for (const char* scene : emu::testing::kShippedScenes) {
    SCOPED_TRACE(scene);
    Plant plant(std::string(EMULATOR_MODELS_DIR) + "/" + scene);
    struct Planned {
      std::string device, fault;
      int at;
      double duration;
    };
    std::vector<Planned> plan;
    for (const auto& d : plant.emu->device_infos())
      for (const auto& f : plant.registry.find(d.type)->faults)
        plan.push_back({d.name, f.name, int(rng() % 100), 0.01 * double(1 + rng() % 50)});
    int begun = 0;
    for (int frame = 0; frame < 200; ++frame) {
      for (const auto& p : plan)
        if (p.at == frame) {
          const std::string why = plant.emu->inject_fault(p.device, p.fault, p.duration, "");
          EXPECT_EQ(why, "") << p.device << " " << p.fault;
          begun += why.empty();
        }
      if (frame == 120) plant.emu->reset();
      plant.emu->step();
    }
    const std::string log = plant.events_text();
    auto count = [&](const std::string& what) {
      size_t n = 0;
      for (size_t at = log.find(what); at != std::string::npos; at = log.find(what, at + 1)) ++n;
      return n;
    };
    EXPECT_EQ(count("\"event\":\"fault_begin\""), size_t(begun));
    EXPECT_EQ(count("\"event\":\"fault_end\""), size_t(begun));
    for (const auto& d : plant.emu->device_infos()) {
      EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
      EXPECT_TRUE(d.faults.empty()) << d.name;
    }
  }
}
