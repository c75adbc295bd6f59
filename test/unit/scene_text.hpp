// Helpers the core's unit tests share (they were written once per test file before the test files
// were compiled in batches, where two of one name clash).
#pragma once
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "emulator/pose.hpp"
#include "emulator/scene.hpp"

namespace emu::testing {

// A scene from YAML text, read by the file loader like any scene: written to a file of its own,
// loaded, removed. Errors name that file.
inline Scene scene_of(const std::string& yaml) {
  static int serial = 0;
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("emu_scene_" + std::to_string(::getpid()) +
                                                                            "_" + std::to_string(serial++) + ".yaml");
  std::ofstream(p) << yaml;
  Scene s = load_scene(p.string());
  std::filesystem::remove(p);
  return s;
}

// A pose at (x, y, z), unrotated.
inline Pose at(double x, double y, double z) { return Pose(Vec3(x, y, z), Quat::Identity()); }

}  // namespace emu::testing
