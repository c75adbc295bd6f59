// Finds device types: native plugins (shared libraries on the plugin path).
#pragma once
#include <string>
#include <vector>

#include "emulator/device.hpp"

namespace emu {

// The entries of a colon-separated path variable (EMULATOR_PLUGIN_PATH, CMAKE_PREFIX_PATH, ...),
// empty ones left out; none if it is unset.
std::vector<std::string> path_list(const char* variable);
// `<prefix>/<below>` for each prefix of CMAKE_PREFIX_PATH: the workspaces a sourced setup.bash
// chains (devel and install spaces), where packages of one's own put device types.
std::vector<std::string> workspace_dirs(const std::string& below);
// Directories of EMULATOR_PLUGIN_PATH, then lib/emulator_plugins of every workspace, then the
// node's own (plugins/ beside the running executable, else the build's).
std::vector<std::string> native_plugin_dirs();
// Loads every lib*.so in `dirs`; one that fails records a failure in the registry and the rest load.
void load_native_plugins(DeviceRegistry& registry, const std::vector<std::string>& dirs);

}  // namespace emu
