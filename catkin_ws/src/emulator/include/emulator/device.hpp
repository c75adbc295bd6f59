// The device contract (see DESIGN.md, "The frame"): every hook is optional but configure.
// Native plugins implement Device and register their types with EMULATOR_REGISTER_DEVICES.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "emulator/entity.hpp"
#include "emulator/event_log.hpp"
#include "emulator/params.hpp"

namespace ros {
class NodeHandle;
}

namespace emu {

class World;
class WorkpieceManager;

// Passed by value to every hook. Devices never read the wall clock for emulation logic.
struct StepInfo {
  double sim_time;     // sim time at the end of this frame (s)
  double dt;           // time since this device's previous call (its period, or the frame's)
  std::uint64_t frame; // frame number, from 1
};

class DeviceContext {
 public:
  virtual ~DeviceContext() = default;
  virtual const std::string& name() const = 0;
  virtual const Params& params() const = 0;
  virtual const Pose& pose() const = 0;             // the device's pose in the world
  virtual const std::string& parent() const = 0;    // entity the device is mounted on, or ""
  virtual const SourceLoc& where() const = 0;       // the scene line that declared it
  virtual const std::string& out_dir() const = 0;   // the run's output folder (--out), "" without one
  virtual World& world() = 0;
  virtual WorkpieceManager& workpieces() = 0;
  virtual void event(const std::string& what, const JsonFields& fields = {}) = 0;
  virtual void event_json(const std::string& what, const std::string& fields_json) = 0;  // fields as a JSON object
  virtual std::mt19937_64& rng() = 0;               // seeded from --seed and the device name
  virtual void listen_contacts(EntityId id) = 0;    // deliver its contact begin/end to on_contact
  // The device's node handle (namespace /<name>, callbacks delivered at frame start on the sim
  // thread), or nullptr when the emulator runs without ROS (unit and integration tests).
  virtual ros::NodeHandle* ros() = 0;
  // Marks the device faulted (it is called no more) and logs why. For hosts of devices, such as
  // the Python host, whose faults arise outside the hooks.
  virtual void fault(const std::string& hook, const std::string& why) = 0;
  virtual bool faulted() const = 0;
};

// One key/value of diagnostics, published on /diagnostics for the device.
using DiagnosticValues = std::vector<std::pair<std::string, std::string>>;

class Device {
 public:
  virtual ~Device() = default;
  virtual void configure(DeviceContext& ctx) = 0;
  virtual void pre_step(const StepInfo&) {}
  virtual void post_step(const StepInfo&) {}
  virtual void on_contact(const ContactEvent&) {}
  virtual void reset() {}
  virtual void shutdown() {}
  virtual void diagnostics(DiagnosticValues&) const {}
};

struct DeviceType {
  std::string name;                 // the `type:` of a scene device
  std::string doc;                  // one line
  std::vector<ParamSpec> params;
  int priority = 0;                 // lower runs first in each phase; ties in scene order
  std::string origin;               // the plugin file or Python module that provides it
  std::function<std::unique_ptr<Device>()> create;
};

class DeviceRegistry {
 public:
  void add(DeviceType type);  // a second type of the same name is an error
  const DeviceType* find(const std::string& name) const;
  std::vector<const DeviceType*> all() const;  // sorted by name
  // Plugins that could not be loaded, with the reason; they fail alone.
  void add_failure(const std::string& origin, const std::string& why) { failures_[origin] = why; }
  const std::map<std::string, std::string>& failures() const { return failures_; }

 private:
  std::map<std::string, DeviceType> types_;
  std::map<std::string, std::string> failures_;
};

}  // namespace emu

// A plugin library defines exactly one registration function with this macro:
//   EMULATOR_REGISTER_DEVICES(registry) { registry.add({...}); }
#define EMULATOR_PLUGIN_ABI 1
#define EMULATOR_REGISTER_DEVICES(reg)                                           \
  extern "C" int emulator_plugin_abi() { return EMULATOR_PLUGIN_ABI; }           \
  extern "C" void emulator_register_devices(::emu::DeviceRegistry& reg)
