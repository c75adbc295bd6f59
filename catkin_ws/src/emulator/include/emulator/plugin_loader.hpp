// Finds device types: native plugins (shared libraries on the plugin path).
#pragma once
#include <string>
#include <vector>

#include "emulator/device.hpp"

namespace emu {

// Directories of EMULATOR_PLUGIN_PATH (colon-separated) followed by the package's own.
std::vector<std::string> native_plugin_dirs();
// Loads every lib*.so in `dirs`; one that fails records a failure in the registry and the rest load.
void load_native_plugins(DeviceRegistry& registry, const std::vector<std::string>& dirs);

}  // namespace emu
