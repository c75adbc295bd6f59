// Devices added to a running emulator (Emulator::add_devices, /emulator/add_devices): they run,
// collide and reset as the scene's own do; a bad entry is refused with its line and adds nothing.
#include <gtest/gtest.h>

#include <random>

#include "plant.hpp"

using namespace emu;

namespace {
const std::string kHall = R"(scene: {frame_rate: 100, substeps: 1, seed: 3}
entities:
  - {name: floor, shapes: [{box: [400, 400, 0.1], pose: {xyz: [0, 0, -0.05]}}]}
  - {name: wall, shapes: [{box: [0.2, 4, 1]}], pose: {xyz: [1.5, 0, 0.5]}}
devices:
  - {type: agv, name: agv_0, pose: {xyz: [-5, -5, 0]}, params: {behaviour: circle, ros: false}}
)";

std::string agv(const std::string& name, double x, double y, const std::string& behaviour = "none") {
  return "- {type: agv, name: " + name + ", pose: {xyz: [" + std::to_string(x) + ", " + std::to_string(y) +
         ", 0]}, params: {behaviour: " + behaviour + ", ros: false}}\n";
}

size_t occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}
}  // namespace

TEST(AddDevices, AnAddedAgvDrivesAndBumpsAsTheScenesOwn) {
  emu::testing::Plant p(kHall);
  p.run(0.5);
  auto added = p.emu->add_devices(agv("agv_1", 0, 0, "circle"), "request");
  ASSERT_EQ(added.error, "");
  ASSERT_EQ(added.names, std::vector<std::string>{"agv_1"});
  EXPECT_EQ(p.emu->device_count(), 2u);
  EXPECT_NE(p.events_text().find(R"("device":"agv_1","event":"device_added","type":"agv")"), std::string::npos);
  p.run(1.0);
  EXPECT_GT(p.at("agv_1").head<2>().norm(), 0.1);  // it drove
  // placed into the wall, it meets it on its first frame
  ASSERT_EQ(p.emu->add_devices(agv("agv_2", 1.2, 0), "request").error, "");
  p.run(0.05);
  EXPECT_NE(p.events_text().find(R"("device":"agv_2","event":"bumper","value":true,"with":"wall")"), std::string::npos);
}

TEST(AddDevices, ADeviceWithARateIsScheduledFromWhenItWasAdded) {
  emu::testing::Plant p(kHall);
  p.run(0.37);
  ASSERT_EQ(
      p.emu->add_devices("{type: agv, name: agv_1, rate: 10, params: {behaviour: circle, ros: false}}", "r").error, "");
  p.run(1.0);  // 100 frames: calls at 0.1 s, 0.2 s, ... after the addition
  for (const auto& d : p.emu->device_infos())
    if (d.name == "agv_1") {
      EXPECT_EQ(d.calls, 2u * 10u) << "pre_step and post_step, ten times each";
    }
}

TEST(AddDevices, BadEntriesAreRefusedWithTheirLineAndAddNothing) {
  emu::testing::Plant p(kHall);
  p.run(0.1);
  const size_t entities = p.world().entity_count();
  struct Case {
    std::string yaml, says;
  } cases[] = {
      {agv("agv_1", 0, 0) + "- {type: no_such_type, name: x}\n", "request:2: device 'x': unknown device type"},
      {agv("agv_1", 0, 0) + "- {type: agv, name: agv_2, params: {behaviour_speed: 1e9}}\n",
       "request:2: device 'agv_2': parameter 'behaviour_speed'"},
      {agv("agv_0", 0, 0), "request:1: a device named 'agv_0' is already in the plant"},
      {agv("agv_1", 0, 0) + agv("agv_1", 1, 1), "request:2: duplicate device name 'agv_1'"},
      {"- {type: agv, name: a, parent: ghost}\n",
       "request:1: device 'a': parent 'ghost' is not an entity of the running world"},
      {"- {type: agv, name: a, colour: red}\n", "request:1: device: unknown key 'colour'"},
      {"- {type: agv, name: a, pose: {xyz: [1e9, 0, 0]}}\n", "request:1"},
      {"- {type: agv, name: a, rate: 10, phase: 0.5}\n", "request:1: device 'a': phase (s)"},
      {"[unclosed", "request:1: YAML syntax error"},
      {"", "request:1: expected a device entry or a list of them"},
      {"42", "request:1: expected a device entry"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.yaml);
    const auto added = p.emu->add_devices(c.yaml, "request");
    EXPECT_TRUE(added.names.empty());
    EXPECT_NE(added.error.find(c.says), std::string::npos) << added.error;
  }
  EXPECT_EQ(p.emu->device_count(), 1u);
  EXPECT_EQ(p.world().entity_count(), entities);
  p.run(0.1);  // and the plant runs on
}

TEST(AddDevices, ADeviceWhoseConfigureFailsLeavesNothingBehind) {
  emu::testing::Plant p(kHall);
  const size_t entities = p.world().entity_count();
  // its body would take the wall's name: the world refuses it inside the AGV's configure()
  const auto added = p.emu->add_devices(agv("agv_1", 3, 3) + agv("wall", 0, 0), "request");
  EXPECT_EQ(added.names, std::vector<std::string>{"agv_1"});
  EXPECT_NE(added.error.find("device 'wall' (agv): configure failed"), std::string::npos) << added.error;
  EXPECT_NE(added.error.find("the name is taken"), std::string::npos) << added.error;
  EXPECT_EQ(p.emu->device_count(), 2u);
  EXPECT_EQ(p.world().entity_count(), entities + 1);  // agv_1's body, nothing of the refused one
  EXPECT_EQ(p.emu->device("wall"), nullptr);
  EXPECT_EQ(p.events_text().find("device_fault"), std::string::npos);  // refused, not a plant fault
  p.run(0.5);
}

TEST(AddDevices, AnAddedDeviceThatNamesADeviceOfThePlantLeavesThatDeviceAlone) {
  // found by the fuzz test below: the device named was configured a second time, and its
  // failure then destroyed the plant's own
  emu::testing::Plant p(std::string(EMULATOR_MODELS_DIR) + "/conveyor/pnf_two_trolleys.yaml");
  p.run(0.2);
  const auto added =
      p.emu->add_devices("{type: pnf_presence_sensor, name: sensor_9, params: {chain: pnf, at: 8.0}}", "request");
  ASSERT_EQ(added.error, "");
  p.run(1.0);
  for (const auto& d : p.emu->device_infos()) EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
  EXPECT_EQ(p.events_text().find("device_fault"), std::string::npos);
}

TEST(AddDevices, AResetTakesAnAddedDeviceBackToWhereItWasAdded) {
  emu::testing::Plant p(kHall);
  p.run(0.5);
  ASSERT_EQ(p.emu->add_devices(agv("agv_1", 2, -3, "circle"), "request").error, "");
  const Vec3 added_at = p.at("agv_1");
  p.run(1.0);
  ASSERT_GT((p.at("agv_1") - added_at).norm(), 0.1);
  p.emu->reset();
  EXPECT_EQ(p.emu->device_count(), 2u);  // it stays in the plant
  EXPECT_NEAR((p.at("agv_1") - added_at).norm(), 0.0, 1e-12);
  p.run(1.0);
  EXPECT_GT((p.at("agv_1") - added_at).norm(), 0.1);  // and drives again, from its first frame
}

TEST(AddDevices, AFleetGrownPastTheQuadtreeStillMeetsWhatItTouches) {
  // Beyond 2,000 kinematic geoms the world moves them to a quadtree over where they are; a fleet
  // that grows later gets a new tree: AGVs added anywhere still touch what they touch.
  emu::testing::Plant p(kHall);
  int next = 1;
  std::string events;
  for (int batch = 0; batch < 6; ++batch) {
    std::string yaml;
    for (int k = 0; k < 700; ++k, ++next)
      yaml += agv("agv_" + std::to_string(next), -190 + (next % 120) * 3.0, -190 + (next / 120) * 3.0 + 0.0, "wander");
    // and two placed into each other, in a corner the tree did not span before this batch
    const double x = 150 - batch * 10.0, y = 150.0;
    yaml += agv("pair_a_" + std::to_string(batch), x, y) + agv("pair_b_" + std::to_string(batch), x + 0.3, y);
    ASSERT_EQ(p.emu->add_devices(yaml, "request").error, "") << batch;
    p.run(0.05);
    events = p.events_text();
    EXPECT_NE(events.find(R"("device":"pair_a_)" + std::to_string(batch) +
                          R"(","event":"bumper","value":true,"with":"pair_b_)" + std::to_string(batch) + "\""),
              std::string::npos)
        << "batch " << batch << ", " << p.emu->device_count() << " devices";
  }
  EXPECT_EQ(p.emu->device_count(), 1u + 6 * 702);
  EXPECT_EQ(occurrences(events, "\"event\":\"device_fault\""), 0u);
}

// Property: any order of additions (good and bad entries), frames and resets keeps the plant
// whole: what was added is there and runs, what was refused left nothing, nothing is faulted.
TEST(AddDevices, PropertyAnyOrderOfAdditionsFramesAndResetsKeepsThePlantWhole) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    emu::testing::Plant p(kHall);
    std::set<std::string> in_plant{"agv_0"};
    int serial = 0;
    for (int op = 0; op < 25; ++op) {
      const int what = std::uniform_int_distribution<int>(0, 9)(rng);
      if (what < 5) {
        std::string yaml;
        bool bad = false;
        std::vector<std::string> names;
        const int n = std::uniform_int_distribution<int>(1, 4)(rng);
        for (int k = 0; k < n; ++k) {
          const int kind = std::uniform_int_distribution<int>(0, 9)(rng);
          std::uniform_real_distribution<double> xy(-150, 150);
          std::string name = "agv_" + std::to_string(++serial);
          if (kind == 0) {  // a name already in the plant
            name = *std::next(in_plant.begin(), std::uniform_int_distribution<size_t>(0, in_plant.size() - 1)(rng));
            bad = true;
          }
          if (kind == 1) {
            yaml += "- {type: agv, name: " + name + ", params: {max_speed: [-1, 0, 0]}}\n";
            bad = true;
          } else {
            yaml += agv(name, xy(rng), xy(rng), kind < 5 ? "wander" : "circle");
          }
          names.push_back(name);
        }
        const auto added = p.emu->add_devices(yaml, "request");
        if (bad) {
          EXPECT_TRUE(added.names.empty()) << yaml;
          EXPECT_NE(added.error, "") << yaml;
        } else {
          EXPECT_EQ(added.error, "") << yaml;
          EXPECT_EQ(added.names, names);
          in_plant.insert(names.begin(), names.end());
        }
      } else if (what < 9) {
        p.run(std::uniform_real_distribution<double>(0.01, 0.3)(rng));
      } else {
        p.emu->reset();
      }
      std::set<std::string> infos;
      for (const auto& d : p.emu->device_infos()) {
        infos.insert(d.name);
        EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
      }
      ASSERT_EQ(infos, in_plant) << "after operation " << op;
      ASSERT_EQ(p.world().entity_count(), 2 + in_plant.size()) << "the floor, the wall and a body per AGV";
      for (const auto& name : in_plant) ASSERT_NE(p.world().find(name), nullptr) << name;
    }
  }
}

namespace {
// A device entry of a scene as YAML text again, renamed.
YAML::Node entry_of(const DeviceSpec& d, const std::string& name) {
  YAML::Node n;
  n["type"] = d.type;
  n["name"] = name;
  if (!d.parent.empty()) n["parent"] = d.parent;
  n["pose"]["xyz"] = std::vector<double>{d.pose.p.x(), d.pose.p.y(), d.pose.p.z()};
  n["pose"]["quat"] = std::vector<double>{d.pose.q.x(), d.pose.q.y(), d.pose.q.z(), d.pose.q.w()};
  if (d.rate > 0) n["rate"] = d.rate;
  if (d.params && d.params.IsMap()) n["params"] = YAML::Clone(d.params);
  return n;
}

std::string text_of(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow << n;
  return std::string("- ") + out.c_str() + "\n";
}
}  // namespace

// Fuzz: mutants of every shipped scene's devices, added to that scene running (nasty parameter
// values, unknown keys, huge poses, bad rates, deleted parameters). Each is added or refused
// with its line; the plant never stops and none of the scene's own devices is faulted.
TEST(AddDevices, FuzzMutantsOfEveryShippedDeviceAreAddedOrRefusedAndThePlantRunsOn) {
  const char* nasty[] = {"-1", "1e300", ".nan", "''", "[]", "{}", "[1e9, -1e9, 0]", "true", "no_such_thing", "-0.0"};
  for (const char* scene : emu::testing::kShippedScenes) {
    SCOPED_TRACE(scene);
    emu::testing::Plant p(std::string(EMULATOR_MODELS_DIR) + "/" + scene);
    std::set<std::string> own;
    for (const auto& d : p.emu->device_infos()) own.insert(d.name);
    std::mt19937 rng(std::hash<std::string>()(scene) & 0xffff);
    const auto specs = p.emu->scene().devices;
    int serial = 0;
    for (int k = 0; k < 24; ++k) {
      const DeviceSpec& d = specs[std::uniform_int_distribution<size_t>(0, specs.size() - 1)(rng)];
      YAML::Node n = entry_of(d, "fuzz_" + std::to_string(++serial));
      const int how = std::uniform_int_distribution<int>(0, 5)(rng);
      std::vector<std::string> keys;
      if (n["params"])
        for (const auto& kv : n["params"]) keys.push_back(kv.first.Scalar());
      const std::string key = keys.empty() ? "" : keys[std::uniform_int_distribution<size_t>(0, keys.size() - 1)(rng)];
      if (how == 1 && !key.empty()) n["params"][key] = YAML::Load(nasty[rng() % 10]);
      if (how == 2 && !key.empty()) n["params"].remove(key);
      if (how == 3) n["params"]["no_such_key"] = 1;
      if (how == 4) n["pose"]["xyz"][rng() % 3] = YAML::Load(nasty[rng() % 10]);
      if (how == 5) n["rate"] = YAML::Load(nasty[rng() % 10]);
      const std::string text = text_of(n);
      SCOPED_TRACE("mutant " + std::to_string(k) + " (" + std::to_string(how) + "): " + text);
      Emulator::Added added;
      ASSERT_NO_THROW(added = p.emu->add_devices(text, "request"));
      if (added.error.empty()) {
        EXPECT_EQ(added.names, std::vector<std::string>{n["name"].Scalar()});
      } else {
        EXPECT_EQ(added.error.rfind("request:1", 0), 0u) << added.error;  // its line, first
        EXPECT_TRUE(added.names.empty());
      }
      ASSERT_NO_THROW(p.run(0.03));
    }
    for (const auto& d : p.emu->device_infos())
      if (own.count(d.name)) {
        EXPECT_FALSE(d.faulted) << d.name << ": " << d.fault;
      }
  }
}
