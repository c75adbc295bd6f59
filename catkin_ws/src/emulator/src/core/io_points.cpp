// IO points: the declarations' checks, and the ports a server of IO reads and writes through.
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <sstream>

#include "device_state.hpp"

namespace emu {

const char* io_type_name(IoType t) {
  switch (t) {
    case IoType::Bool:
      return "bool";
    case IoType::Int:
      return "int";
    case IoType::Float:
      return "float";
  }
  return "?";
}

const char* io_direction_name(IoDirection d) {
  switch (d) {
    case IoDirection::In:
      return "in";
    case IoDirection::Out:
      return "out";
    case IoDirection::InOut:
      return "in/out";
  }
  return "?";
}

namespace {

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

// A port is a point of one device; it holds the device's record, which lives as long as the
// emulator, and a slot with the point's value as the record last read it (DeviceState::served).
// Not file-local: the store below, a member type of Emulator, holds them.
class DevicePort final : public IoPort {
 public:
  DevicePort(DeviceState& target, const IoPointSpec& spec, double& slot) : target_(target), spec_(spec), value_(slot) {
    value_ = target_.read_io_point(spec_);
    target_.served.push_back({&spec_, &value_});
  }
  const IoPointSpec& spec() const override { return spec_; }
  const std::string& device() const override { return target_.name(); }
  double read() override { return value_; }
  const double* value_slot() const override { return &value_; }
  std::string write(double value, const std::string& via) override { return target_.write_io_point(spec_, value, via); }

 private:
  DeviceState& target_;
  const IoPointSpec& spec_;
  double& value_;
};

// The ports side by side, and their values apart from them, packed (a deque never moves what it
// holds): the values a frame refreshes and a server reads are then eight to a cache line, not one
// line per port somewhere on the heap. A server reading a thousand points after the sim thread
// slept through a frame period meets them cold: the fewer lines, the fewer misses.
struct Emulator::IoPortStore {
  std::deque<double> values;
  std::deque<DevicePort> ports;
  std::map<std::pair<std::string, std::string>, DevicePort*> by_name;
};

void Emulator::IoPortStoreDeleter::operator()(IoPortStore* s) const { delete s; }

// The device's points in one loop, its state checked once: a server reads every point every
// frame, and on a scene of a thousand idle devices the call per point was most of what serving
// cost (bench_modbus.py --instructions).
void DeviceState::refresh_io() {
  if (!configured || is_faulted || !device) return invalidate_io();
  try {
    for (auto& p : served) {
      const double v = device->read_io(p.spec->name);
      *p.value = p.spec->type == IoType::Bool ? (v != 0 ? 1.0 : 0.0) : v;
    }
  } catch (const std::exception& e) {
    emu->mark_faulted(*this, "read_io", e.what());
    invalidate_io();
  }
}

void DeviceState::invalidate_io() {
  for (auto& p : served) *p.value = std::numeric_limits<double>::quiet_NaN();
}

namespace {

// A point's range is a parameter's range: one check and one wording serve both.
ParamSpec as_param(const IoPointSpec& p) {
  ParamSpec s{p.name, ParamType::Double, "0", p.doc};
  s.min = p.min;
  s.max = p.max;
  return s;
}

}  // namespace

std::string IoPointSpec::check_write(double value) const {
  if (!writable()) return name + ": an output, not written from outside";
  if (const std::string why = as_param(*this).check_number(value); !why.empty()) return name + ": " + why;
  if (type == IoType::Bool && value != 0 && value != 1) return name + ": must be 0 or 1, not " + number(value);
  if (type == IoType::Int && value != std::floor(value)) return name + ": must be whole, not " + number(value);
  return "";
}

std::string IoPointSpec::range_text() const { return type == IoType::Bool ? "" : as_param(*this).range_text(); }

IoPort* Emulator::io_port(const std::string& device_name, const std::string& point, std::string& why) {
  if (!io_ports_) io_ports_.reset(new IoPortStore);
  const auto key = std::make_pair(device_name, point);
  if (auto f = io_ports_->by_name.find(key); f != io_ports_->by_name.end()) return f->second;
  DeviceState* target = state_of(device_name);
  if (!target) {
    why = "no device '" + device_name + "' in this scene";
    return nullptr;
  }
  std::string names;
  for (const auto& p : target->type->io_points) {
    if (p.name == point)
      return io_ports_->by_name[key] = &io_ports_->ports.emplace_back(*target, p, io_ports_->values.emplace_back(0.0));
    names += (names.empty() ? "" : ", ") + p.name;
  }
  why = "device '" + device_name + "' (" + target->type->name + ") has no IO point '" + point + "' (" +
        (names.empty() ? "it has none" : "it has: " + names) + ")";
  return nullptr;
}

double DeviceState::read_io_point(const IoPointSpec& point) {
  // Not through run_hook (nor refresh_io): a read is not a call of the device's to be timed and
  // counted. A throw still faults the device, as in any hook.
  if (!configured || is_faulted || !device) return std::numeric_limits<double>::quiet_NaN();
  try {
    const double v = device->read_io(point.name);
    return point.type == IoType::Bool ? (v != 0 ? 1.0 : 0.0) : v;
  } catch (const std::exception& e) {
    emu->mark_faulted(*this, "read_io", e.what());
    return std::numeric_limits<double>::quiet_NaN();
  }
}

std::string DeviceState::write_io_point(const IoPointSpec& point, double value, const std::string& via) {
  std::string why = point.check_write(value);
  if (why.empty() && (is_faulted || !configured)) why = point.name + ": the device is down (" + fault_reason + ")";
  if (why.empty()) {
    emu->run_hook(*this, "write_io", [&] { why = device->write_io(point.name, value); });
    if (is_faulted && why.empty()) why = point.name + ": the device failed taking it (" + fault_reason + ")";
  }
  if (!why.empty())
    event("bad_command", JsonFields().add("via", via).add("point", point.name).add("value", value).add("error", why));
  else
    refresh_io();  // what the write changed is read back at once
  return why;
}

}  // namespace emu
