// Devices added to a running plant: an AGV that enters the hall, a robot cell put in while the
// line runs, a fleet grown until the frame rate falls (the paper's section 6.3). Each is made,
// checked and configured as a scene's devices are at the start, then joins the plant.
#include <algorithm>
#include <functional>
#include <set>

#include "device_state.hpp"
#include "emulator/emulator.hpp"

namespace emu {

Emulator::Added Emulator::add_devices(const std::string& yaml_text, const std::string& origin) {
  if (!world_) return Added{{}, "the emulator is not configured yet"};
  try {
    return add_devices(
        parse_devices(yaml_text, origin, [this](const std::string& n) { return world_->find(n) != nullptr; }));
  } catch (const ConfigError& e) {
    return Added{{}, e.what()};
  }
}

Emulator::Added Emulator::add_devices(const std::vector<DeviceSpec>& specs) {
  if (!world_) return Added{{}, "the emulator is not configured yet"};
  std::map<std::string, DeviceState*> by_name;
  for (auto& d : devices_) by_name[d->spec.name] = d.get();
  // Every entry checked (type, parameters, the devices they name) before any is configured: a
  // request with a typo adds nothing.
  std::vector<std::string> errors;
  std::vector<std::unique_ptr<DeviceState>> made;
  for (const auto& spec : specs) {
    if (by_name.count(spec.name)) {
      errors.push_back(spec.where.str() + ": a device named '" + spec.name + "' is already in the plant");
      continue;
    }
    if (!spec.parent.empty() && !world_->find(spec.parent)) {
      errors.push_back(spec.where.str() + ": device '" + spec.name + "': parent '" + spec.parent +
                       "' is not an entity of the running world");
      continue;
    }
    if (auto d = make_device(spec, seed_, errors)) {
      link_needs_of(*d, by_name, errors);
      by_name[spec.name] = d.get();  // a later entry may name an earlier one
      made.push_back(std::move(d));
    }
  }
  if (!errors.empty()) return Added{{}, join_lines(errors)};

  // Configured as at the start: a device another names comes first. One that fails is not
  // added; what it made goes with it, and nothing may still point at it.
  std::vector<DeviceState*> batch;
  for (auto& d : made) batch.push_back(d.get());
  const std::set<DeviceState*> mine(batch.begin(), batch.end());
  // only the new ones: a device of the plant that a new one names is configured already (or
  // failed at the start, which configure_device tells the new one)
  const auto is_new = [&](DeviceState& d) { return mine.count(&d) > 0; };
  in_need_order(batch, is_new, [&](DeviceState& d) {
    const EntityId first = world_->next_id();
    configure_device(d, errors, false);
    if (d.configured) {
      world_->mark_initial_since(first);  // a reset takes it back to this
      return;
    }
    std::vector<EntityId> its;
    world_->for_each([&](const Entity& e) {
      if (e.id >= first) its.push_back(e.id);
    });
    for (auto it = its.rbegin(); it != its.rend(); ++it)
      if (world_->get(*it)) world_->remove(*it);
    for (auto& [id, listeners] : contact_listeners_)
      listeners.erase(std::remove(listeners.begin(), listeners.end(), &d), listeners.end());
    d.device.reset();
  });

  world_->choose_broad_phase();  // once, over the whole batch: a tree over part of it leaves the rest at its root
  Added out;
  const double now = run_time();
  for (auto& d : made) {
    if (!d->configured) {
      refused_.push_back(std::move(d));
      continue;
    }
    d->schedule_from(now);
    d->refresh_io();
    events_.write(d->spec.name, "device_added", JsonFields().add("type", d->spec.type));
    out.names.push_back(d->spec.name);
    // in call order: after every device of its priority or a lower one
    const int prio = d->type->priority;
    auto at = std::upper_bound(devices_.begin(), devices_.end(), prio,
                               [](int p, const auto& other) { return p < other->type->priority; });
    devices_.insert(at, std::move(d));
  }
  out.error = join_lines(errors);
  events_.flush();
  return out;
}

}  // namespace emu
