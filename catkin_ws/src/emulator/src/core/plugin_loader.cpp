#include "emulator/plugin_loader.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace emu {

std::vector<std::string> path_list(const char* variable) {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv(variable)) {
    std::stringstream ss(env);
    std::string d;
    while (std::getline(ss, d, ':'))
      if (!d.empty()) dirs.push_back(d);
  }
  return dirs;
}

std::vector<std::string> workspace_dirs(const std::string& below) {
  std::vector<std::string> dirs;
  for (const auto& prefix : path_list("CMAKE_PREFIX_PATH")) dirs.push_back(prefix + "/" + below);
  return dirs;
}

std::vector<std::string> native_plugin_dirs() {
  std::vector<std::string> dirs = path_list("EMULATOR_PLUGIN_PATH");
  for (const auto& d : workspace_dirs("lib/emulator_plugins")) dirs.push_back(d);
  // the node's own: beside it (lib/emulator/plugins in a devel and an install space alike)
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::is_directory(exe.parent_path() / "plugins", ec))
    dirs.push_back((exe.parent_path() / "plugins").string());
#ifdef EMULATOR_PLUGIN_DIR
  dirs.push_back(EMULATOR_PLUGIN_DIR);
#endif
  return dirs;
}

void load_native_plugins(DeviceRegistry& registry, const std::vector<std::string>& dirs) {
  std::vector<std::string> seen;
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> libs;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.path().extension() == ".so") libs.push_back(entry.path());
    std::sort(libs.begin(), libs.end());
    for (const auto& lib : libs) {
      const std::string file = lib.filename().string();
      if (std::find(seen.begin(), seen.end(), file) != seen.end()) continue;  // earlier dirs win
      seen.push_back(file);
      const std::string path = lib.string();
      void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!h) {
        registry.add_failure(path, dlerror());
        continue;
      }
      auto abi = reinterpret_cast<int (*)()>(dlsym(h, "emulator_plugin_abi"));
      auto reg = reinterpret_cast<void (*)(DeviceRegistry&)>(dlsym(h, "emulator_register_devices"));
      if (!abi || !reg) {
        registry.add_failure(path, "not an emulator plugin (no EMULATOR_REGISTER_DEVICES)");
        continue;
      }
      if (abi() != EMULATOR_PLUGIN_ABI) {
        registry.add_failure(path, "built for plugin ABI " + std::to_string(abi()) + ", this emulator has " +
                                       std::to_string(EMULATOR_PLUGIN_ABI) + ": rebuild it");
        continue;
      }
      // Types are registered through a scratch registry so that origins are filled in here.
      DeviceRegistry scratch;
      try {
        reg(scratch);
        for (const DeviceType* t : scratch.all()) {
          DeviceType copy = *t;
          copy.origin = path;
          registry.add(copy);
        }
      } catch (const std::exception& e) {
        registry.add_failure(path, e.what());
      }
    }
  }
}

}  // namespace emu
