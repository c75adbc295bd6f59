// Scene files (YAML, human-written, under models/): settings, includes, static geometry, free
// bodies, regions and devices. Every error names the file and line.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "emulator/entity.hpp"
#include "emulator/params.hpp"
#include "emulator/workpieces.hpp"
#include "emulator/world.hpp"

namespace emu {

struct SceneSettings {
  std::string name = "scene";
  double frame_rate = 100;      // frames per second of sim time
  int substeps = 5;             // physics steps per frame
  double tf_rate = 50;          // /tf publications per second of sim time (0: every frame)
  double clock_rate = 0;        // /clock publications per second of sim time (0: every frame)
  double diagnostics_rate = 1;  // /diagnostics publications per second of sim time
  unsigned long seed = 0;       // overridden by --seed
  PhysicsSettings physics;      // physics_dt is derived: 1 / (frame_rate * substeps)
  WorkpieceSettings workpieces;
  double frame_period() const { return 1.0 / frame_rate; }
};

struct DeviceSpec {
  std::string type;
  std::string name;
  std::string parent;  // entity it is mounted on ("" = world)
  Pose pose;           // relative to the parent
  double rate = 0;     // Hz of sim time; 0 = every frame
  double phase = 0;    // s its calls are offset by, in [0, 1 / rate): devices of one rate need not run in one frame
  YAML::Node params;   // validated against the type's declared parameters when created
  SourceLoc where;
};

// One entry of the scene's `faults:`: scheduled ({at, device, fault, duration, params}: begins at
// `at` s of run time, lasts `duration` s, 0: until cleared) or at random ({device, fault, mtbf,
// mttr, params}: failures and repairs drawn from exponential distributions with these means, from
// the run's seed). The device and fault are checked against the registry when the scene starts.
struct FaultPlan {
  std::string device, fault;
  double at = -1;  // scheduled: run time of the start (s); < 0 for a random one
  double duration = 0;
  double mtbf = 0, mttr = 0;  // random: mean time between failures and to repair (s)
  YAML::Node params;
  SourceLoc where;
};

struct Scene {
  SceneSettings settings;
  std::vector<FaultPlan> faults;
  std::vector<EntitySpec> entities;
  std::vector<SourceLoc> entity_where;
  std::vector<Region> regions;
  std::vector<DeviceSpec> devices;
  std::vector<WorkpieceType> workpiece_types;
  std::vector<SourceLoc> workpiece_where;
  std::vector<std::string> files;         // the scene file and every include, absolute
  std::vector<std::string> python_paths;  // extra directories for Python devices (scene key)
  std::vector<std::string> warnings;      // legal but probably not meant ("file: why")
};

// Throws ConfigError("file:line: what is wrong") on any error. `fault_plans`: files of a
// `faults:` list only (--faults), added to the scene's own.
Scene load_scene(const std::string& path, const std::vector<std::string>& fault_plans = {});

// Device entries for a running emulator (Emulator::add_devices): YAML text of one entry, a list
// of them, or {devices: [...]}, checked as a scene file's are; errors say "origin:line: ...".
// Names are unique among the entries (the caller checks them against its devices);
// `entity_exists`: whether a parent is in the world.
std::vector<DeviceSpec> parse_devices(const std::string& yaml_text, const std::string& origin,
                                      const std::function<bool(const std::string&)>& entity_exists);

// Shared by the scene loader and devices: read a pose written as
//   {xyz: [x, y, z], rpy: [r, p, y]}  or  {xyz: [...], quat: [x, y, z, w]}  or  [x, y, z].
Pose parse_pose(const YAML::Node& n, const SourceLoc& where);
Vec3 parse_vec3(const YAML::Node& n, const SourceLoc& where, const std::string& what);
// A number of a device's own YAML structure (a track's radius, a fleet's count), finite and in
// [lo, hi]; the error names the file and line of `n`.
double parse_number(const YAML::Node& n, const SourceLoc& where, const std::string& what, double lo, double hi);
// The same, a whole number.
long parse_whole(const YAML::Node& n, const SourceLoc& where, const std::string& what, long lo, long hi);
// The same with every coordinate in [lo, hi].
Vec3 parse_vec3(const YAML::Node& n, const SourceLoc& where, const std::string& what, double lo, double hi);
// Throws ConfigError naming both lines when any map in `n` (at any depth) repeats a key: YAML
// parsers keep the first silently, so a second `frame_rate:` would be ignored without a word.
void reject_duplicate_keys(const YAML::Node& n, const std::string& file);
// A shape entry, e.g. {box: [x, y, z], pose: ...}; mesh paths are relative to `base_dir`.
Shape parse_shape(const YAML::Node& n, const SourceLoc& where, const std::string& base_dir);
SourceLoc loc_of(const YAML::Node& n, const std::string& file);
// An entity entry of a scene (also what Python devices hand to World.spawn).
EntitySpec parse_entity(const YAML::Node& n, const SourceLoc& where, const std::string& base_dir);

}  // namespace emu
