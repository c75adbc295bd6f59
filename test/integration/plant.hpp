// A scene loaded with the real plugins (native and Python) and stepped headless, with its event
// log at hand: the fixture of the integration tests.
#pragma once
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "emulator/emulator.hpp"
#include "emulator/plugin_loader.hpp"
#include "emulator/python_host.hpp"

namespace emu::testing {

// Every scene under models/ (a test fails when one is added and not listed: test_shipped_scenes).
inline const char* const kShippedScenes[] = {
    "agv/agv_floor.yaml",
    "agv/agv_floor_differential.yaml",
    "agv/agv_floor_noise.yaml",
    "agv/crossing.yaml",
    "cells/cnc_cell.yaml",
    "cells/robot_cell.yaml",
    "cells/vision_test.yaml",
    "conveyor/pnf_two_trolleys.yaml",
    "demonstrator/demonstrator.yaml",
    "example.yaml",
    "feeder/feeder.yaml",
};

class Plant {
 public:
  // `scene`: a file, or YAML text (then written to a file of its own) when it has a newline.
  explicit Plant(const std::string& scene, std::vector<std::string> python_dirs = {}) {
    namespace fs = std::filesystem;
    dir_ = fs::temp_directory_path() / ("emu_plant_" + std::to_string(::getpid()) + "_" + std::to_string(serial()++));
    fs::create_directories(dir_);
    std::string file = scene;
    if (scene.find('\n') != std::string::npos) {
      file = (dir_ / "scene.yaml").string();
      std::ofstream(file) << scene;
    }
    load_native_plugins(registry, {EMULATOR_PLUGIN_BUILD_DIR});
    PythonHost::instance().register_types(registry, PythonHost::device_dirs(python_dirs));
    EmulatorOptions o;
    o.out_dir = (dir_ / "out").string();
    emu = std::make_unique<Emulator>(load_scene(file), registry, o);
    emu->add_hooks(&PythonHost::instance());
    emu->configure();
  }
  ~Plant() {
    emu.reset();
    std::filesystem::remove_all(dir_);
  }
  World& world() { return emu->world(); }
  WorkpieceManager& workpieces() { return emu->workpieces(); }
  void run(double seconds) {
    const int frames = int(seconds * emu->scene().settings.frame_rate + 0.5);
    for (int i = 0; i < frames; ++i) emu->step();
  }
  Vec3 at(const std::string& entity) { return world().world_pose(world().id_of(entity)).p; }
  // One of a device's diagnostics ("" if it has no such key).
  std::string diagnostic(const std::string& device, const std::string& key) {
    for (const auto& d : emu->device_infos())
      if (d.name == device)
        for (const auto& [k, v] : d.values)
          if (k == key) return v;
    return "";
  }
  // Every line of events.jsonl so far.
  std::vector<std::string> events() {
    emu->events().flush();
    std::ifstream f(dir_ / "out" / "events.jsonl");
    std::vector<std::string> v;
    for (std::string l; std::getline(f, l);) v.push_back(l);
    return v;
  }
  std::string events_text() {
    std::string all;
    for (const auto& l : events()) all += l + "\n";
    return all;
  }
  // The events of one frame, from "device" on (without the time and frame).
  std::vector<std::string> events_of_frame(std::uint64_t frame) {
    std::vector<std::string> v;
    const std::string key = "\"frame\":" + std::to_string(frame) + ",";
    for (const auto& l : events())
      if (l.find(key) != std::string::npos) v.push_back(l.substr(l.find("\"device\"")));
    return v;
  }
  // The names of one device's events, in order.
  std::vector<std::string> event_names(const std::string& device) {
    std::vector<std::string> v;
    for (const auto& l : events())
      if (l.find("\"device\":\"" + device + "\"") != std::string::npos) {
        auto e = l.find("\"event\":\"") + 9;
        v.push_back(l.substr(e, l.find('"', e) - e));
      }
    return v;
  }

  DeviceRegistry registry;
  std::unique_ptr<Emulator> emu;

 private:
  static int& serial() {
    static int s = 0;
    return s;
  }
  std::filesystem::path dir_;
};

}  // namespace emu::testing
