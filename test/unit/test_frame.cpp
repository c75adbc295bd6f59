// The frame (docs/architecture.md): phase order, device order (priority, then scene order), per-device
// rates, contact delivery, faults that stay with their device, and configure errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "emulator/emulator.hpp"

#include "scene_text.hpp"

using namespace emu;
using emu::testing::scene_of;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> g_log;

class Recorder : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    if (ctx.params().get_bool("sense")) {
      EntitySpec s;
      s.name = ctx.name() + "/volume";
      s.sensor = true;
      s.shapes.push_back(Shape::box(Vec3(1, 1, 1)));
      ctx.listen_contacts(ctx.world().add(s));
    }
    g_log.push_back("configure " + ctx.name());
  }
  void pre_step(const StepInfo& i) override { log("pre", i); }
  void post_step(const StepInfo& i) override { log("post", i); }
  void on_contact(const ContactEvent& e) override {
    g_log.push_back(std::string(e.kind == ContactEvent::Kind::Begin ? "begin " : "end ") + ctx_->name() + " " +
                    e.other_name);
  }
  void log(const char* what, const StepInfo& i) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s %s f%llu t%.2f dt%.2f", what, ctx_->name().c_str(),
                  static_cast<unsigned long long>(i.frame), i.sim_time, i.dt);
    g_log.push_back(buf);
  }
  DeviceContext* ctx_ = nullptr;
};

class Faulty : public Device {
 public:
  void configure(DeviceContext&) override {}
  void pre_step(const StepInfo& i) override {
    g_log.push_back("faulty " + std::to_string(i.frame));
    if (i.frame == 2) throw std::runtime_error("motor driver on fire");
  }
};

// Names a recorder (`leader`) and a peer (`peer`), and looks for what it is told to (`look_for`).
class Follower : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    const std::string leader = ctx.params().get_string("leader");
    if (!leader.empty())
      g_log.push_back("configure " + ctx.name() + (ctx.find_device<Recorder>(leader) ? " after " : " without ") +
                      leader);
    const std::string other = ctx.params().get_string("look_for");
    if (!other.empty()) ctx.find_device<Device>(other);
  }
};

// Tries to change the world where it may only read it.
class Meddler : public Device {
 public:
  void configure(DeviceContext& ctx) override { ctx_ = &ctx; }
  void pre_step(const StepInfo& i) override { spawn("pre_" + std::to_string(i.frame)); }
  void post_step(const StepInfo& i) override { spawn("post_" + std::to_string(i.frame)); }
  void spawn(const std::string& name) {
    EntitySpec s;
    s.name = name;
    ctx_->world().add(s);
  }
  DeviceContext* ctx_ = nullptr;
};

template <class T>
DeviceType type_of(const std::string& name, std::vector<ParamSpec> params = {}, int priority = 0) {
  auto t = DeviceType::of<T>(name);
  t.doc = "a test device";
  t.params = std::move(params);
  t.priority = priority;
  return t;
}

DeviceRegistry make_registry() {
  DeviceRegistry r;
  std::vector<ParamSpec> p = {{"sense", ParamType::Bool, "false", "make a sensing volume"}};
  r.add(type_of<Recorder>("recorder", p));
  r.add(type_of<Recorder>("early_recorder", p, -5));
  r.add(type_of<Faulty>("faulty"));
  r.add(type_of<Meddler>("meddler"));
  r.add(type_of<Follower>("follower",
                          {ParamSpec{"leader", ParamType::String, "''", "a recorder"}.names_device("recorder"),
                           ParamSpec{"peer", ParamType::String, "''", "another follower"}.names_device("follower"),
                           {"look_for", ParamType::String, "''", "a device it does not name"}},
                          -10));
  return r;
}

}  // namespace

TEST(Frame, PhaseAndDeviceOrder) {
  g_log.clear();
  DeviceRegistry reg = make_registry();
  Emulator emu(scene_of(R"(
scene: {frame_rate: 100, substeps: 2}
entities:
  - {name: cart, body: kinematic, shapes: [{box: [0.1, 0.1, 0.1]}], pose: [5, 0, 0]}
devices:
  - {type: recorder, name: a, params: {sense: true}}
  - {type: early_recorder, name: b}
  - {type: recorder, name: c}
)"),
               reg, EmulatorOptions());
  emu.configure();
  EXPECT_EQ(g_log, (std::vector<std::string>{"configure b", "configure a", "configure c"}));
  g_log.clear();
  emu.step();
  // the cart enters a's volume between frame 1 and 2: its begin is delivered after physics
  emu.world().set_local_pose(emu.world().id_of("cart"), Pose(Vec3(0.2, 0, 0), Quat::Identity()));
  emu.step();
  std::vector<std::string> expect = {
      "pre b f1 t0.01 dt0.01",  "pre a f1 t0.01 dt0.01",  "pre c f1 t0.01 dt0.01",  "post b f1 t0.01 dt0.01",
      "post a f1 t0.01 dt0.01", "post c f1 t0.01 dt0.01", "pre b f2 t0.02 dt0.01",  "pre a f2 t0.02 dt0.01",
      "pre c f2 t0.02 dt0.01",  "begin a cart",           "post b f2 t0.02 dt0.01", "post a f2 t0.02 dt0.01",
      "post c f2 t0.02 dt0.01",
  };
  EXPECT_EQ(g_log, expect);
}

TEST(Frame, SlowDevicesRunAtTheirRateWithTheirPeriod) {
  g_log.clear();
  DeviceRegistry reg = make_registry();
  Emulator emu(scene_of("scene: {frame_rate: 100}\ndevices:\n  - {type: recorder, name: slow, rate: 25}\n"), reg,
               EmulatorOptions());
  emu.configure();
  g_log.clear();
  for (int i = 0; i < 12; ++i) emu.step();
  std::vector<std::string> expect = {
      "pre slow f4 t0.04 dt0.04",  "post slow f4 t0.04 dt0.04", "pre slow f8 t0.08 dt0.04",
      "post slow f8 t0.08 dt0.04", "pre slow f12 t0.12 dt0.04", "post slow f12 t0.12 dt0.04",
  };
  EXPECT_EQ(g_log, expect);
}

TEST(Frame, AFaultStaysWithItsDevice) {
  g_log.clear();
  DeviceRegistry reg = make_registry();
  fs::path out = fs::temp_directory_path() / ("emu_fault_" + std::to_string(::getpid()));
  EmulatorOptions o;
  o.out_dir = out.string();
  {
    Emulator emu(scene_of("devices:\n  - {type: faulty, name: f}\n  - {type: recorder, name: r}\n"), reg, o);
    emu.configure();
    for (int i = 0; i < 4; ++i) emu.step();
    auto infos = emu.device_infos();
    ASSERT_EQ(infos.size(), 2u);
    EXPECT_TRUE(infos[0].faulted);
    EXPECT_EQ(infos[0].fault, "pre_step: motor driver on fire");
    EXPECT_FALSE(infos[1].faulted);
  }
  int faulty_calls = 0, recorder_pre = 0;
  for (const auto& l : g_log) {
    faulty_calls += l.rfind("faulty", 0) == 0;
    recorder_pre += l.rfind("pre r", 0) == 0;
  }
  EXPECT_EQ(faulty_calls, 2);  // frames 1 and 2, never again
  EXPECT_EQ(recorder_pre, 4);
  std::ifstream ev(out / "events.jsonl");
  std::string all((std::istreambuf_iterator<char>(ev)), std::istreambuf_iterator<char>());
  EXPECT_NE(
      all.find(
          R"({"t":0.02,"frame":2,"device":"f","event":"device_fault","hook":"pre_step","error":"motor driver on fire"})"),
      std::string::npos)
      << all;
  fs::remove_all(out);
}

TEST(Frame, ConfigureErrorsAreCollectedAndNamed) {
  DeviceRegistry reg = make_registry();
  reg.add_failure("/plugins/libbroken.so", "undefined symbol: foo");
  Emulator emu(
      scene_of("devices:\n  - {type: conveyor, name: c1}\n  - {type: recorder, name: r, params: {sens: true}}\n"), reg,
      EmulatorOptions());
  try {
    emu.configure();
    FAIL();
  } catch (const ConfigError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find(":2: device 'c1': unknown device type 'conveyor'"), std::string::npos) << m;
    EXPECT_NE(m.find("(a plugin failed to load: /plugins/libbroken.so: undefined symbol: foo)"), std::string::npos)
        << m;
    EXPECT_NE(m.find(":3: device 'r': parameter 'sens': unknown parameter (this type takes: sense)"), std::string::npos)
        << m;
  }
}

TEST(Frame, KeepGoingRunsTheRest) {
  DeviceRegistry reg = make_registry();
  EmulatorOptions o;
  o.keep_going = true;
  Emulator emu(scene_of("devices:\n  - {type: conveyor, name: c1}\n  - {type: recorder, name: r}\n"), reg, o);
  emu.configure();
  EXPECT_EQ(emu.device_count(), 1u);
  g_log.clear();
  emu.step();
  EXPECT_EQ(g_log.size(), 2u);
}

// A device that names another (ParamSpec::names_device) is configured after it, whatever the
// priorities and the scene's order say, and finds it; a name that is not there, of the wrong
// type, or a cycle is an error naming the parameter.
TEST(Frame, NamedDevicesAreConfiguredFirst) {
  g_log.clear();
  DeviceRegistry reg = make_registry();
  Emulator emu(scene_of("devices:\n  - {type: follower, name: f, params: {leader: a}}\n  - {type: recorder, name: a}\n"
                        "  - {type: follower, name: g}\n"),
               reg, EmulatorOptions());
  emu.configure();
  EXPECT_EQ(g_log, (std::vector<std::string>{"configure a", "configure f after a"}));  // g names none
  auto error_of = [&](const std::string& devices) {
    Emulator e(scene_of("devices:\n" + devices), reg, EmulatorOptions());
    try {
      e.configure();
    } catch (const ConfigError& x) {
      return std::string(x.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("  - {type: follower, name: f, params: {leader: zz}}\n")
                .find(":2: device 'f': parameter 'leader': no recorder named 'zz' in this scene"),
            std::string::npos);
  EXPECT_NE(error_of("  - {type: follower, name: f, params: {leader: g}}\n  - {type: faulty, name: g}\n")
                .find("no recorder named 'g'"),
            std::string::npos);
  const std::string cycle =
      error_of("  - {type: follower, name: f, params: {peer: g}}\n  - {type: follower, name: g, params: {peer: f}}\n");
  EXPECT_NE(cycle.find("devices name each other in a cycle: f -> g -> f"), std::string::npos) << cycle;
  EXPECT_NE(error_of("  - {type: follower, name: f, params: {look_for: a}}\n  - {type: recorder, name: a}\n")
                .find("looked for device 'a', which none of its parameters names"),
            std::string::npos);
}

// post_step reads the settled world (as Gazebo's PostUpdate does): a device that changes it
// there is faulted, and what it did in pre_step stands.
TEST(Frame, ThePostStepWorldIsReadOnly) {
  DeviceRegistry reg = make_registry();
  Emulator emu(scene_of("devices:\n  - {type: meddler, name: m}\n  - {type: recorder, name: r}\n"), reg,
               EmulatorOptions());
  emu.configure();
  emu.step();
  emu.step();
  auto infos = emu.device_infos();
  EXPECT_TRUE(infos[0].faulted);
  EXPECT_EQ(infos[0].fault, "post_step: cannot add an entity in post_step: the world is read-only there");
  EXPECT_FALSE(infos[1].faulted);
  EXPECT_NE(emu.world().id_of("pre_1"), kNoEntity);
  EXPECT_EQ(emu.world().id_of("post_1"), kNoEntity);
  EXPECT_EQ(emu.world().id_of("pre_2"), kNoEntity);  // faulted: called no more
  // and the world is writable again after the phase
  EntitySpec s;
  s.name = "later";
  EXPECT_NE(emu.world().add(s), kNoEntity);
}
