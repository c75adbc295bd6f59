// The device contract (see docs/architecture.md, "The device contract"): every hook is optional but configure.
// Native plugins implement Device and register their types with EMULATOR_REGISTER_DEVICES.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <typeinfo>
#include <vector>

#include "emulator/entity.hpp"
#include "emulator/event_log.hpp"
#include "emulator/io_points.hpp"
#include "emulator/params.hpp"

namespace emu {

class World;
class WorkpieceManager;

// Passed by value to every hook. Devices never read the wall clock for emulation logic.
struct StepInfo {
  double sim_time;      // sim time at the end of this frame (s)
  double dt;            // time since this device's previous call (its period, or the frame's)
  std::uint64_t frame;  // frame number, from 1
  // sim time since this run began: the start, or the last reset (sim time itself never goes
  // back, so that controllers on /use_sim_time keep their clocks). What a device schedules in
  // the scene's terms (an order at 5 s) counts in run time.
  double run_time = 0;
};

// A fault a device type can suffer, declared with the type (--list-devices shows it) and
// injected by name (/emulator/faults/inject, or the scene's `faults:`). The core keeps the
// schedule, the events (fault_begin, fault_end) and the diagnostics (ERROR while it lasts); the
// device behaves as the real one does with that fault, through the interfaces it already has.
struct FaultSpec {
  std::string name;
  std::string doc;                // one line
  std::vector<ParamSpec> params;  // what an injection may set, checked as a scene's parameters
};

class DeviceContext {
 public:
  virtual ~DeviceContext() = default;
  virtual const std::string& name() const = 0;
  virtual const Params& params() const = 0;
  virtual const Pose& pose() const = 0;            // the device's pose in the world
  virtual const std::string& parent() const = 0;   // entity the device is mounted on, or ""
  virtual const SourceLoc& where() const = 0;      // the scene line that declared it
  virtual const std::string& out_dir() const = 0;  // the run's output folder (--out), "" without one
  virtual World& world() = 0;
  virtual WorkpieceManager& workpieces() = 0;
  virtual void event(const std::string& what, const JsonFields& fields = {}) = 0;
  virtual void event_json(const std::string& what, const std::string& fields_json) = 0;  // fields as a JSON object
  virtual std::mt19937_64& rng() = 0;             // seeded from --seed and the device name
  virtual void listen_contacts(EntityId id) = 0;  // deliver its contact begin/end to on_contact
  // What a part outside the core gives this device, found by its type: the ROS bridge gives a
  // node handle (use emu::ros_node from "emulator/ros.hpp"). nullptr when no part gives one
  // (without ROS: unit and integration tests, --no-ros). The core holds these without knowing them.
  template <class T>
  T* facility() {
    return static_cast<T*>(find_facility(typeid(T)));
  }
  virtual void* find_facility(const std::type_info& type) = 0;
  // Another device of the scene, configured before this one because one of this device's
  // parameters names it (ParamSpec::names_device); nullptr if there is none of that name and type.
  template <class T>
  T* find_device(const std::string& name) {
    return dynamic_cast<T*>(find_device_any(name));
  }
  virtual class Device* find_device_any(const std::string& name) = 0;
  // Marks the device faulted (it is called no more) and logs why. For hosts of devices, such as
  // the Python host, whose faults arise outside the hooks.
  virtual void fault(const std::string& hook, const std::string& why) = 0;
  virtual bool faulted() const = 0;
  // A port to IO point `point` of device `device` (any of the scene's), for a device that serves
  // IO to the outside; nullptr, and `why`, when there is no such device or point. Valid for the
  // emulator's lifetime; used on the sim thread only.
  virtual IoPort* io_port(const std::string& device, const std::string& point, std::string& why) = 0;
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
  // Back to the state configure() left (queues, counters, timers, its entities' poses), as after
  // the start; the emulator's reset has already restored the world. Latched topics are said again.
  virtual void reset() {}
  // A declared fault begins (active) or ends; `params` are the injection's, validated against
  // the fault's declaration. A device may be told a fault begins again after a reset() of its own.
  virtual void set_fault(const std::string& /*fault*/, bool /*active*/, const Params& /*params*/) {}
  virtual void shutdown() {}
  virtual void diagnostics(DiagnosticValues&) const {}
  // The value of a declared IO point now (bool: 0 or 1). Sim thread.
  virtual double read_io(const std::string& /*point*/) const { return 0; }
  // A write to a declared writable IO point, already checked against its declaration (type,
  // range); applied at once, as the device's own command would be: "" when taken, else why not
  // (the core writes the bad_command event). Sim thread, at the start of a frame.
  virtual std::string write_io(const std::string& point, double /*value*/) { return point + ": not writable"; }
};

// A device type, registered by named fields:
//   auto t = emu::DeviceType::of<MySensor>("my_sensor");
//   t.doc = "one line";
//   t.params = {{"size", ParamType::Vec3, "[0.1, 0.1, 0.1]", "extents (m)"}};
//   registry.add(std::move(t));
struct DeviceType {
  std::string name;  // the `type:` of a scene device
  std::string doc;   // one line
  std::vector<ParamSpec> params;
  std::vector<FaultSpec> faults;
  std::vector<IoPointSpec> io_points;
  int priority = 0;    // lower runs first in each phase; ties in scene order
  std::string origin;  // set by the loader: the plugin file or Python module that provides it
  std::function<std::unique_ptr<Device>()> create;

  template <class T>
  static DeviceType of(std::string name) {
    DeviceType t;
    t.name = std::move(name);
    t.create = [] { return std::make_unique<T>(); };
    return t;
  }
};

class DeviceRegistry {
 public:
  void add(DeviceType type);  // a second type of the same name is an error
  const DeviceType* find(const std::string& name) const;
  std::vector<const DeviceType*> all() const;  // sorted by name
  // Plugins that could not be loaded, with the reason; they fail alone.
  void add_failure(const std::string& origin, const std::string& why) { failures_[origin] = why; }
  const std::map<std::string, std::string>& failures() const { return failures_; }
  const FaultSpec* find_fault(const std::string& type, const std::string& fault) const;

 private:
  std::map<std::string, DeviceType> types_;
  std::map<std::string, std::string> failures_;
};

}  // namespace emu

// A plugin library defines exactly one registration function with this macro:
//   EMULATOR_REGISTER_DEVICES(registry) { registry.add({...}); }
#define EMULATOR_PLUGIN_ABI 4  // 4: IO points (IoPointSpec, read_io, write_io, io_port); 3: faults
#define EMULATOR_REGISTER_DEVICES(reg)                                 \
  extern "C" int emulator_plugin_abi() { return EMULATOR_PLUGIN_ABI; } \
  extern "C" void emulator_register_devices(::emu::DeviceRegistry& reg)
