// Faults injected on purpose (requests, the scene's schedule, random failures): the core keeps
// who suffers what until when, and tells the device; the device behaves as the real one would.
#include <cmath>
#include <random>

#include "device_state.hpp"
#include "emulator/emulator.hpp"

namespace emu {

namespace {

constexpr double kLongestFault = 1e7;  // s of sim time, as the scene's faults: allow

std::string names_of(const std::vector<FaultSpec>& faults) {
  std::string s;
  for (const auto& f : faults) s += (s.empty() ? "" : ", ") + f.name;
  return s.empty() ? "none" : s;
}

// The injection's params as they are shown in the event log: YAML (or JSON) as a JSON value.
std::string to_json(const YAML::Node& n) {
  if (!n || n.IsNull()) return "{}";
  if (n.IsMap()) {
    std::string s;
    for (const auto& kv : n) s += (s.empty() ? "" : ",") + json_string(kv.first.Scalar()) + ":" + to_json(kv.second);
    return "{" + s + "}";
  }
  if (n.IsSequence()) {
    std::string s;
    for (const auto& v : n) s += (s.empty() ? "" : ",") + to_json(v);
    return "[" + s + "]";
  }
  double v;
  if (YAML::convert<double>::decode(n, v) && std::isfinite(v)) return json_number(v);
  if (n.Scalar() == "true" || n.Scalar() == "false") return n.Scalar();
  return json_string(n.Scalar());
}

}  // namespace

const FaultSpec* DeviceRegistry::find_fault(const std::string& type, const std::string& fault) const {
  const DeviceType* t = find(type);
  if (!t) return nullptr;
  for (const auto& f : t->faults)
    if (f.name == fault) return &f;
  return nullptr;
}

DeviceState* Emulator::state_of(const std::string& name) {
  for (auto& d : devices_)
    if (d->spec.name == name) return d.get();
  return nullptr;
}

void Emulator::plan_faults(std::vector<std::string>* errors) {
  planned_.clear();
  fault_rng_.seed(seed_ ^ stable_hash("faults"));
  for (const auto& plan : scene_.faults) {
    DeviceState* d = state_of(plan.device);
    std::string why;
    if (!d)
      why = "no device '" + plan.device + "' in this scene";
    else if (!registry_.find_fault(d->spec.type, plan.fault))
      why = "device '" + plan.device + "' (" + d->spec.type + ") has no fault '" + plan.fault +
            "' (its faults: " + names_of(d->type->faults) + ")";
    else if (plan.params) {
      try {
        Params::validate(registry_.find_fault(d->spec.type, plan.fault)->params, plan.params, plan.where, plan.device);
      } catch (const ConfigError& e) {
        why = e.what();
      }
    }
    if (!why.empty()) {
      if (errors) errors->push_back(plan.where.str() + ": fault: " + why);
      continue;
    }
    const double next = plan.at >= 0 ? plan.at : std::exponential_distribution<double>(1.0 / plan.mtbf)(fault_rng_);
    planned_.push_back({&plan, d, next});
  }
}

void Emulator::update_faults() {
  for (auto& d : devices_) {
    if (faults_active_ == 0) break;  // a frame of 10,000 devices need not look at each
    for (auto it = d->active_faults.begin(); it != d->active_faults.end();) {
      const std::string fault = it->first;
      const std::uint64_t until = it->second.until_frame;
      ++it;  // end_fault erases this one
      if (until > 0 && frame() >= until) end_fault(*d, fault, "over");
    }
  }
  const double run_t = run_time();
  for (auto& p : planned_) {
    if (p.next < 0 || run_t + 1e-9 < p.next) continue;
    const FaultPlan& plan = *p.plan;
    const bool random = plan.at < 0;
    const double duration =
        random ? std::max(frame_period(), std::exponential_distribution<double>(1.0 / plan.mttr)(fault_rng_))
               : plan.duration;
    std::string params;
    if (plan.params) {
      YAML::Emitter out;
      out << YAML::Flow << plan.params;
      params = out.c_str();
    }
    const std::string why = inject_fault(plan.device, plan.fault, duration, params, random ? "random" : "schedule");
    if (!why.empty())  // already suffering it, or faulted: the plan goes on
      events_.write(plan.device, "fault_skipped", JsonFields().add("fault", plan.fault).add("why", why));
    p.next = random ? run_t + duration + std::exponential_distribution<double>(1.0 / plan.mtbf)(fault_rng_) : -1;
  }
}

std::string Emulator::inject_fault(const std::string& device, const std::string& fault, double duration,
                                   const std::string& params, const std::string& source) {
  DeviceState* d = state_of(device);
  if (!d) return "no device '" + device + "' in this scene";
  const FaultSpec* spec = registry_.find_fault(d->spec.type, fault);
  if (!spec)
    return "device '" + device + "' (" + d->spec.type + ") has no fault '" + fault +
           "' (its faults: " + names_of(d->type->faults) + ")";
  if (!(duration >= 0 && duration <= kLongestFault))
    return "duration must be in [0, 1e7] s of sim time (0: until cleared), not " + std::to_string(duration);
  if (d->is_faulted) return "device '" + device + "' is faulted (" + d->fault_reason + "): it takes no faults";
  if (d->active_faults.count(fault)) return "device '" + device + "' suffers '" + fault + "' already: clear it first";
  Params p;
  YAML::Node given;
  try {
    given = params.empty() ? YAML::Node() : YAML::Load(params);
    if (given && !given.IsNull() && !given.IsMap()) return "params must be a JSON object, not '" + params + "'";
    p = Params::validate(spec->params, given, SourceLoc{"fault " + fault, 0}, device);
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const YAML::Exception& e) {
    return "params are not JSON: " + std::string(e.what());
  }
  // over at the first frame `duration` s after this one (at least the next)
  const std::uint64_t frames =
      duration > 0 ? std::max<std::uint64_t>(1, std::uint64_t(std::ceil(duration * scene_.settings.frame_rate - 1e-6)))
                   : 0;
  d->active_faults[fault] = DeviceState::ActiveFault{frame(), frames ? frame() + frames : 0, source, p};
  ++faults_active_;
  events_.write(device, "fault_begin",
                JsonFields()
                    .add("fault", fault)
                    .add("duration", duration)
                    .add("source", source)
                    .add_raw("params", to_json(given)));
  run_hook(*d, "set_fault", [&] { d->device->set_fault(fault, true, p); });
  return "";
}

std::string Emulator::clear_fault(const std::string& device, const std::string& fault) {
  DeviceState* d = state_of(device);
  if (!d) return "no device '" + device + "' in this scene";
  if (fault.empty()) {
    while (!d->active_faults.empty()) end_fault(*d, d->active_faults.begin()->first, "cleared");
    return "";
  }
  if (!d->active_faults.count(fault)) return "device '" + device + "' does not suffer '" + fault + "' now";
  end_fault(*d, fault, "cleared");
  return "";
}

void Emulator::end_fault(DeviceState& d, const std::string& fault, const char* why) {
  auto f = d.active_faults.find(fault);
  if (f == d.active_faults.end()) return;
  const DeviceState::ActiveFault a = f->second;
  d.active_faults.erase(f);
  --faults_active_;
  events_.write(d.spec.name, "fault_end",
                JsonFields()
                    .add("fault", fault)
                    .add("lasted", double(frame() - a.since_frame) / scene_.settings.frame_rate)
                    .add("why", std::string(why)));
  run_hook(d, "set_fault", [&] { d.device->set_fault(fault, false, a.params); });
}

}  // namespace emu
