#include "emulator/emulator.hpp"

#include "device_state.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <typeindex>

namespace emu {

namespace {
double process_cpu_ms() {  // every thread of the process
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
}  // namespace

std::uint64_t stable_hash(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void DeviceRegistry::add(DeviceType type) {
  auto f = types_.find(type.name);
  if (f != types_.end())
    throw ConfigError("device type '" + type.name + "' is provided twice: by " + f->second.origin + " and by " +
                      type.origin);
  const std::string name = type.name;
  types_.emplace(name, std::move(type));
}

const DeviceType* DeviceRegistry::find(const std::string& name) const {
  auto f = types_.find(name);
  return f == types_.end() ? nullptr : &f->second;
}

std::vector<const DeviceType*> DeviceRegistry::all() const {
  std::vector<const DeviceType*> v;
  for (const auto& [n, t] : types_) v.push_back(&t);
  return v;
}

Emulator::Emulator(Scene scene, const DeviceRegistry& registry, EmulatorOptions options)
    : scene_(std::move(scene)), registry_(registry), options_(std::move(options)) {}

Emulator::~Emulator() { shutdown(); }

void Emulator::configure() {
  if (!options_.out_dir.empty()) {
    std::filesystem::create_directories(options_.out_dir);
    if (!events_.open(options_.out_dir + "/events.jsonl"))
      throw ConfigError(options_.out_dir + "/events.jsonl: cannot open for writing");
    if (!perf_.open(options_.out_dir + "/perf.csv"))
      throw ConfigError(options_.out_dir + "/perf.csv: cannot open for writing");
  }
  const unsigned long seed = options_.seed_given ? options_.seed : scene_.settings.seed;
  seed_ = seed;
  world_ = std::make_unique<SteppedWorld>(scene_.settings.physics);
  auto check_interrupted = [this] {
    if (options_.interrupted && options_.interrupted()) throw Interrupted("stopped while configuring");
  };
  for (size_t i = 0; i < scene_.entities.size(); ++i) {
    if ((i & 255) == 0) check_interrupted();
    try {
      world_->add(scene_.entities[i]);
    } catch (const std::exception& e) {
      throw ConfigError(scene_.entity_where[i].str() + ": " + e.what());
    }
  }
  for (const auto& r : scene_.regions) world_->add_region(r);
  workpieces_ = std::make_unique<WorkpieceManager>(*world_, events_, scene_.settings.workpieces);
  for (size_t i = 0; i < scene_.workpiece_types.size(); ++i) {
    try {
      workpieces_->add_type(scene_.workpiece_types[i]);
    } catch (const std::exception& e) {
      throw ConfigError(scene_.workpiece_where[i].str() + ": " + e.what());
    }
  }
  events_.set_time(0, 0);
  events_.write("emulator", "start",
                JsonFields()
                    .add("scene", scene_.settings.name)
                    .add("seed", long(seed))
                    .add("frame_rate", scene_.settings.frame_rate)
                    .add("substeps", scene_.settings.substeps));

  // Create every device first, so all errors are reported together.
  std::vector<std::string> errors;
  for (const auto& spec : scene_.devices)
    if (auto d = make_device(spec, seed, errors)) devices_.push_back(std::move(d));
  throw_if_errors(errors);
  std::stable_sort(devices_.begin(), devices_.end(),
                   [](const auto& a, const auto& b) { return a->type->priority < b->type->priority; });
  link_needs(errors);
  throw_if_errors(errors);
  // configured in call order, except that a device another names comes before it
  std::vector<DeviceState*> all;
  for (auto& d : devices_) all.push_back(d.get());
  in_need_order(
      all, [](DeviceState&) { return true; },
      [&](DeviceState& d) {
        check_interrupted();
        configure_device(d, errors);
      });
  plan_faults(&errors);
  events_.flush();
  throw_if_errors(errors);
  for (auto& d : devices_) d->refresh_io();  // points served before their device had configured
  // what reset() goes back to
  world_->mark_initial();
  workpieces_->mark_initial();
  last_cpu_ms_ = process_cpu_ms();  // frame 1's CPU is frame 1's, not the start's
  last_frame_end_ = std::chrono::steady_clock::now();
}

void Emulator::throw_if_errors(const std::vector<std::string>& errors) const {
  if (errors.empty() || options_.keep_going) return;
  throw ConfigError(join_lines(errors));
}

std::unique_ptr<DeviceState> Emulator::make_device(const DeviceSpec& spec, unsigned long seed,
                                                   std::vector<std::string>& errors) {
  auto d = std::make_unique<DeviceState>();
  d->emu = this;
  d->spec = spec;
  d->type = registry_.find(spec.type);
  if (!d->type) {
    std::string msg = spec.where.str() + ": device '" + spec.name + "': unknown device type '" + spec.type + "'";
    for (const auto& [origin, why] : registry_.failures())
      msg += "\n  (a plugin failed to load: " + origin + ": " + why + ")";
    msg += "\n  run with --list-devices to see the types that are available";
    errors.push_back(msg);
    return nullptr;
  }
  try {
    d->params_ = Params::validate(d->type->params, spec.params, spec.where, spec.name);
  } catch (const ConfigError& e) {
    errors.push_back(e.what());
    return nullptr;
  }
  d->world_pose = spec.pose;
  if (!spec.parent.empty()) d->world_pose = world_->world_pose(world_->id_of(spec.parent)) * spec.pose;
  d->rng_.seed(seed ^ stable_hash(spec.name));
  d->period = spec.rate > 0 ? 1.0 / spec.rate : 0;
  d->phase = d->period > 0 ? spec.phase : 0;
  d->schedule_from(0);
  return d;
}

// The devices each device's parameters name (ParamSpec::device_type): they must exist, be of
// the declared type, and not need it back.
void Emulator::link_needs(std::vector<std::string>& errors) {
  std::map<std::string, DeviceState*> by_name;
  for (auto& d : devices_) by_name[d->spec.name] = d.get();
  for (auto& d : devices_) link_needs_of(*d, by_name, errors);
  // a cycle would leave no order: name it
  std::map<DeviceState*, int> mark;  // 1 on the path, 2 done
  std::function<bool(DeviceState*, std::string&)> cyclic = [&](DeviceState* d, std::string& path) {
    if (mark[d] == 2) return false;
    if (mark[d] == 1) return path += d->spec.name, true;
    mark[d] = 1;
    for (auto& [name, other] : d->needs) {
      std::string here = path + d->spec.name + " -> ";
      if (cyclic(other, here)) return path = here, true;
    }
    mark[d] = 2;
    return false;
  };
  for (auto& d : devices_) {
    std::string path;
    if (cyclic(d.get(), path)) {
      errors.push_back(d->spec.where.str() + ": device '" + d->spec.name +
                       "': devices name each other in a cycle: " + path);
      return;
    }
  }
}

void Emulator::link_needs_of(DeviceState& d, const std::map<std::string, DeviceState*>& by_name,
                             std::vector<std::string>& errors) {
  for (const auto& spec : d.type->params) {
    if (spec.device_type.empty()) continue;
    const std::string name = d.params_.get_string(spec.name);
    if (name.empty()) continue;
    auto f = by_name.find(name);
    if (f == by_name.end() || f->second->type->name != spec.device_type) {
      const std::string why = "no " + spec.device_type + " named '" + name + "' in this scene";
      errors.push_back(d.params_.invalid(spec.name, why).what());
      d.is_faulted = true;
      d.fault_reason = why;
      continue;
    }
    d.needs[name] = f->second;
  }
}

void Emulator::configure_device(DeviceState& d, std::vector<std::string>& errors, bool fault_event) {
  if (d.is_faulted) return;  // named a device that is not there
  auto fail = [&](const std::string& msg, const std::string& why) {
    errors.push_back(msg);
    d.is_faulted = true;
    d.fault_reason = why;
    if (fault_event)
      events_.write(d.spec.name, "device_fault", JsonFields().add("hook", "configure").add("error", why));
  };
  for (auto& [name, other] : d.needs)
    if (other->is_faulted) {  // at the start: it failed to configure; while running, maybe a fault since
      const std::string why = "needs '" + name + "', which " +
                              (other->configured ? "is faulted (" + other->fault_reason + ")" : "failed to configure");
      return fail(d.spec.where.str() + ": device '" + d.spec.name + "': " + why, why);
    }
  try {
    d.device = d.type->create();
    d.device->configure(d);
    d.configured = true;
    events_.write(d.spec.name, "configured", JsonFields().add("type", d.spec.type));
  } catch (const ConfigError& e) {
    fail(e.what(), e.what());  // a device's own configuration error names its file and line already
  } catch (const std::exception& e) {
    fail(d.spec.where.str() + ": device '" + d.spec.name + "' (" + d.spec.type + "): configure failed: " + e.what(),
         e.what());
  }
}

void Emulator::mark_faulted(DeviceState& d, const std::string& hook, const std::string& why) {
  if (d.is_faulted) return;
  d.is_faulted = true;
  d.invalidate_io();
  d.fault_reason = hook + ": " + why;
  events_.write(d.spec.name, "device_fault", JsonFields().add("hook", hook).add("error", why));
  std::fprintf(stderr, "[emulator] device '%s' faulted in %s: %s\n", d.spec.name.c_str(), hook.c_str(), why.c_str());
}

void Emulator::dispatch_contacts() {
  for (const auto& pe : world_->take_pair_events()) {
    for (int side = 0; side < 2; ++side) {
      EntityId self = side ? pe.b : pe.a, other = side ? pe.a : pe.b;
      auto f = contact_listeners_.find(self);
      if (f == contact_listeners_.end()) continue;
      ContactEvent ev;
      ev.kind = pe.begin ? ContactEvent::Kind::Begin : ContactEvent::Kind::End;
      ev.entity = self;
      ev.other = other;
      ev.entity_name = side ? pe.b_name : pe.a_name;
      ev.other_name = side ? pe.a_name : pe.b_name;
      for (DeviceState* d : f->second) run_hook(*d, "on_contact", [&] { d->device->on_contact(ev); });
    }
  }
}

StepInfo Emulator::step() {
  const auto t0 = std::chrono::steady_clock::now();
  const double wait_ms = std::chrono::duration<double, std::milli>(t0 - last_frame_end_).count();
  const std::uint64_t frame = ++frame_;
  const double t = sim_time();
  const double dt = frame_period();
  const double run_t = run_time();
  events_.set_time(t, frame);
  // 1. deliver queued messages, calls and packets; faults begin and end
  for (auto* h : hooks_) h->deliver();
  update_faults();
  // Which devices run this frame, and the period each one sees.
  auto& due = due_;  // kept between frames: no allocation per frame
  due.clear();
  for (auto& d : devices_) {
    if (d->is_faulted) continue;
    if (d->period > 0) {
      if (run_t + 1e-9 < d->next_due) continue;
      d->next_due += d->period;
      if (d->next_due <= run_t) d->next_due = run_t + d->period;
    }
    StepInfo info{t, run_t - d->last_call, frame, run_t};
    if (d->period == 0) info.dt = dt;
    d->last_call = run_t;
    due.emplace_back(d.get(), info);
  }
  // 2. pre_step
  for (auto& [d, info] : due) run_hook(*d, "pre_step", [dev = d, &i = info] { dev->device->pre_step(i); });
  // 3. physics
  const auto physics0 = std::chrono::steady_clock::now();
  world_->step(scene_.settings.substeps, frame);
  const double physics_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - physics0).count();
  workpieces_->update(dt);  // settled bodies freeze and go back to the pool
  // 4. contact events
  dispatch_contacts();
  // 5. post_step: devices read the settled world, and change nothing in it
  world_->set_read_only("post_step");
  for (auto& [d, info] : due) {
    run_hook(*d, "post_step", [dev = d, &i = info] { dev->device->post_step(i); });
    if (!d->served.empty()) d->refresh_io();  // its IO points, while its memory is at hand
  }
  world_->set_read_only(nullptr);
  // 6. publish
  StepInfo info{t, dt, frame, run_t};
  for (auto* h : hooks_) h->publish(info);
  events_.flush();
  const auto end = std::chrono::steady_clock::now();  // the frame's end, and the next one's wait from here
  const double ms = std::chrono::duration<double, std::milli>(end - t0).count();
  stats_.last_ms = ms;
  stats_.max_ms = std::max(stats_.max_ms, ms);
  stats_.sum_ms += ms;
  ++stats_.frames;
  const double cpu = process_cpu_ms();
  perf_.write({frame, t, ms, cpu - last_cpu_ms_, stats_.overruns, world_->entity_count(), world_->moving_count(),
               world_->moved_in(frame), devices_.size(), physics_ms, wait_ms});
  last_cpu_ms_ = cpu;
  if (frame % 100 == 0) perf_.flush();
  last_frame_end_ = end;
  return info;
}

void Emulator::reset() {
  const double t = sim_time();
  events_.set_time(t, frame());
  // faults end first: a device hears of it before its state goes back
  for (auto& d : devices_)
    while (!d->active_faults.empty()) end_fault(*d, d->active_faults.begin()->first, "reset");
  const size_t workpieces = workpieces_->reset();
  world_->restore_initial();
  run_start_frame_ = frame();
  events_.write("emulator", "reset", JsonFields().add("workpieces", long(workpieces)).add("seed", long(seed_)));
  plan_faults(nullptr);
  for (auto& d : devices_) {
    d->rng_.seed(seed_ ^ stable_hash(d->spec.name));
    d->schedule_from(0);           // as at the start, in run time
    if (!d->configured) continue;  // it never ran: nothing to go back to
    if (d->is_faulted) {
      d->is_faulted = false;
      events_.write(d->spec.name, "device_recovered", JsonFields().add("after", d->fault_reason));
      d->fault_reason.clear();
    }
    run_hook(*d, "reset", [&] { d->device->reset(); });
    d->refresh_io();
  }
  for (auto* h : hooks_) h->on_reset();
  events_.flush();
}

std::string Emulator::reset_device(const std::string& name) {
  DeviceState* d = state_of(name);
  if (!d) return "no device '" + name + "' in this scene";
  if (!d->configured) return "device '" + name + "' failed to configure (" + d->fault_reason + "): it cannot be reset";
  events_.write(name, "reset", JsonFields());
  d->rng_.seed(seed_ ^ stable_hash(name));
  if (d->is_faulted) {
    d->is_faulted = false;
    events_.write(name, "device_recovered", JsonFields().add("after", d->fault_reason));
    d->fault_reason.clear();
  }
  run_hook(*d, "reset", [&] { d->device->reset(); });
  for (const auto& [fault, a] : d->active_faults)
    run_hook(*d, "set_fault", [&, f = fault] { d->device->set_fault(f, true, a.params); });
  d->refresh_io();
  events_.flush();
  return d->is_faulted ? "device '" + name + "' failed to reset: " + d->fault_reason : "";
}

void Emulator::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  for (auto& d : devices_)
    if (d->device) {
      try {
        d->device->shutdown();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "[emulator] device '%s' shutdown: %s\n", d->spec.name.c_str(), e.what());
      }
    }
  if (world_) {
    events_.write("emulator", "stop", JsonFields().add("frames", long(frame())).add("overruns", long(stats_.overruns)));
  }
  events_.close();
  perf_.close();
  devices_.clear();  // devices go before the world they hold handles into
}

std::vector<Emulator::DeviceInfo> Emulator::device_infos() const {
  std::vector<DeviceInfo> v;
  for (const auto& d : devices_) {
    DeviceInfo i{d->spec.name, d->spec.type, d->is_faulted, d->fault_reason, d->calls, d->busy_ms, {}, {}};
    for (const auto& [fault, a] : d->active_faults) i.faults.push_back(fault);
    if (d->device && !d->is_faulted) {
      try {
        d->device->diagnostics(i.values);
      } catch (const std::exception& e) {
        i.values.emplace_back("diagnostics_error", e.what());
      }
    }
    v.push_back(std::move(i));
  }
  return v;
}

Device* Emulator::device(const std::string& name) {
  for (auto& d : devices_)
    if (d->spec.name == name) return d->device.get();
  return nullptr;
}

}  // namespace emu
