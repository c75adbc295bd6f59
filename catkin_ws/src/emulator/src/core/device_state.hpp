// The core's record of one configured device: the DeviceContext it sees, and what the core keeps
// about it (its faults, its schedule, its timing). Private to the core's sources.
#pragma once
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <typeindex>
#include <vector>

#include "emulator/emulator.hpp"

namespace emu {

// Errors one to a line, as the core reports what several devices got wrong.
inline std::string join_lines(const std::vector<std::string>& lines) {
  std::string all;
  for (const auto& l : lines) all += (all.empty() ? "" : "\n") + l;
  return all;
}

// One configured device: the context it sees, and what the core keeps about it.
struct DeviceState final : DeviceContext {
  // What every frame reads of every device first, together: with a thousand devices, each of
  // these scattered over the record (the random generator alone is 2.5 KB) was a cache miss.
  Emulator* emu = nullptr;
  std::unique_ptr<Device> device;
  bool configured = false;  // configure() returned
  bool is_faulted = false;
  double period = 0;     // 0: every frame
  double next_due = 0;   // run time of the next call
  double phase = 0;      // s its calls are offset by
  double last_call = 0;  // run time of the previous call
  // its first call one period (and its phase) after run time t, then every period: at the start,
  // after a reset, and from when a device is added to a running plant
  void schedule_from(double t) {
    last_call = t;
    next_due = t + period + phase;
  }
  std::uint64_t calls = 0;
  double busy_ms = 0;
  // The values of its points that ports serve, kept where the ports read them: read from the
  // device right after its post_step (its memory is in the cache then) and after a write, so
  // that a server reading a thousand points each frame reads a thousand doubles, not a thousand
  // devices (that was 50 ns a point here, in cache misses). NaN while faulted.
  struct ServedPoint {
    const IoPointSpec* spec;
    double* value;
  };
  std::vector<ServedPoint> served;

  DeviceSpec spec;
  const DeviceType* type = nullptr;
  Params params_;
  Pose world_pose;
  std::map<std::type_index, void*> facilities;  // asked of the hooks once per type
  std::map<std::string, DeviceState*> needs;    // the devices its parameters name
  std::string fault_reason;
  struct ActiveFault {
    // in frames, so that a reset run's faults end where its first run's did; until 0: cleared only
    std::uint64_t since_frame, until_frame;
    std::string source;  // request, schedule, random
    Params params;
  };
  std::map<std::string, ActiveFault> active_faults;
  std::mt19937_64 rng_;

  const std::string& name() const override { return spec.name; }
  const Params& params() const override { return params_; }
  const Pose& pose() const override { return world_pose; }
  const std::string& parent() const override { return spec.parent; }
  const SourceLoc& where() const override { return spec.where; }
  const std::string& out_dir() const override { return emu->options_.out_dir; }
  World& world() override { return *emu->world_; }
  WorkpieceManager& workpieces() override { return *emu->workpieces_; }
  void event(const std::string& what, const JsonFields& fields) override {
    emu->events_.write(spec.name, what, fields);
  }
  void event_json(const std::string& what, const std::string& fields_json) override {
    emu->events_.write_json(spec.name, what, fields_json);
  }
  std::mt19937_64& rng() override { return rng_; }
  void listen_contacts(EntityId id) override {
    emu->world_->set_contact_events(id, true);
    auto& v = emu->contact_listeners_[id];
    if (std::find(v.begin(), v.end(), this) == v.end()) v.push_back(this);
  }
  void* find_facility(const std::type_info& type) override {
    auto [it, fresh] = facilities.try_emplace(std::type_index(type), nullptr);
    for (size_t i = 0; fresh && !it->second && i < emu->hooks_.size(); ++i)
      it->second = emu->hooks_[i]->facility(*this, type);
    return it->second;
  }
  Device* find_device_any(const std::string& name) override {
    auto f = needs.find(name);
    if (f == needs.end())
      throw std::logic_error("device '" + spec.name + "' looked for device '" + name +
                             "', which none of its parameters names (declare it with ParamSpec::names_device)");
    return f->second->is_faulted ? nullptr : f->second->device.get();
  }
  void fault(const std::string& hook, const std::string& why) override { emu->mark_faulted(*this, hook, why); }
  bool faulted() const override { return is_faulted; }
  IoPort* io_port(const std::string& device, const std::string& point, std::string& why) override {
    return emu->io_port(device, point, why);
  }
  // A declared point of this device, read or written through its hooks (a throw faults it).
  double read_io_point(const IoPointSpec& point);
  std::string write_io_point(const IoPointSpec& point, double value, const std::string& via);
  void refresh_io();
  void invalidate_io();
};

// Calls `visit` on each of `devices` in their order, except that a device another names (its
// needs) comes before it, each device once. A device `take` refuses is not visited, nor is
// anything entered through it: at the start every device is taken; when devices are added to a
// running plant, only the new ones.
inline void in_need_order(const std::vector<DeviceState*>& devices, const std::function<bool(DeviceState&)>& take,
                          const std::function<void(DeviceState&)>& visit) {
  std::set<DeviceState*> done;
  std::function<void(DeviceState&)> go = [&](DeviceState& d) {
    if (!take(d) || !done.insert(&d).second) return;
    for (auto& [name, other] : d.needs) go(*other);
    visit(d);
  };
  for (DeviceState* d : devices) go(*d);
}

template <typename F>
void Emulator::run_hook(DeviceState& d, const char* hook, F&& f) {
  if (d.is_faulted || !d.device) return;
  // Devices are timed on one frame in 16 (their busy time is that, scaled): two clock reads
  // per hook per frame are a measurable share of a frame with 10,000 devices.
  const bool timed = (frame() & 15) == 0;
  const auto t0 = timed ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point();
  try {
    f();
  } catch (const std::exception& e) {
    // A device that throws is faulted and reported; the rest of the plant runs on.
    mark_faulted(d, hook, e.what());
  }
  if (timed) d.busy_ms += 16 * std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++d.calls;
}

}  // namespace emu
