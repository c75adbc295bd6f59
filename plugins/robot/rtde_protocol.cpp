#include "rtde_protocol.hpp"

#include <cmath>
#include <cstring>
#include <functional>
#include <sstream>
#include <unordered_map>

namespace emu::robot::rtde {

bool FrameReader::next(Package& out, bool& broken) {
  broken = false;
  const std::size_t have = buf_.size() - start_;
  if (have < kHeader) return false;
  const std::size_t size = std::size_t(buf_[start_]) << 8 | buf_[start_ + 1];
  if (size < kHeader) {
    broken = true;
    return false;
  }
  if (have < size) return false;
  out.type = buf_[start_ + 2];
  out.payload.assign(buf_.begin() + long(start_ + kHeader), buf_.begin() + long(start_ + size));
  start_ += size;
  if (start_ > 4096 && start_ * 2 > buf_.size()) {  // drop what was read, now and then
    buf_.erase(buf_.begin(), buf_.begin() + long(start_));
    start_ = 0;
  }
  return true;
}

std::vector<std::uint8_t> frame(std::uint8_t type, const std::vector<std::uint8_t>& payload) {
  Writer w;
  w.u16(std::uint16_t(kHeader + payload.size()));
  w.u8(type);
  w.bytes.insert(w.bytes.end(), payload.begin(), payload.end());
  return w.bytes;
}

void Writer::u16(std::uint16_t v) {
  u8(std::uint8_t(v >> 8));
  u8(std::uint8_t(v));
}
void Writer::u32(std::uint32_t v) {
  u16(std::uint16_t(v >> 16));
  u16(std::uint16_t(v));
}
void Writer::u64(std::uint64_t v) {
  u32(std::uint32_t(v >> 32));
  u32(std::uint32_t(v));
}
void Writer::f64(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, 8);
  u64(b);
}

std::uint64_t Reader::un(int bytes) {
  if (at + std::size_t(bytes) > n) {
    short_read = true;
    at = n;
    return 0;
  }
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = v << 8 | p[at++];
  return v;
}
double Reader::f64() {
  const std::uint64_t b = un(8);
  double v;
  std::memcpy(&v, &b, 8);
  return v;
}
std::string Reader::rest() {
  std::string s(reinterpret_cast<const char*>(p + at), n - at);
  at = n;
  return s;
}

const char* type_name(VarType t) {
  switch (t) {
    case VarType::Bool:
      return "BOOL";
    case VarType::UInt8:
      return "UINT8";
    case VarType::UInt32:
      return "UINT32";
    case VarType::UInt64:
      return "UINT64";
    case VarType::Int32:
      return "INT32";
    case VarType::Double:
      return "DOUBLE";
    case VarType::Vector3D:
      return "VECTOR3D";
    case VarType::Vector6D:
      return "VECTOR6D";
    case VarType::Vector6Int32:
      return "VECTOR6INT32";
  }
  return "?";
}

int type_size(VarType t) {
  switch (t) {
    case VarType::Bool:
    case VarType::UInt8:
      return 1;
    case VarType::UInt32:
    case VarType::Int32:
      return 4;
    case VarType::UInt64:
    case VarType::Double:
      return 8;
    case VarType::Vector3D:
    case VarType::Vector6Int32:
      return 24;
    case VarType::Vector6D:
      return 48;
  }
  return 0;
}

namespace {

using Put = std::function<void(const ArmSnapshot&, const ControllerOutputs&, Writer&)>;
struct OutputVar {
  std::string name;
  VarType type;
  Put put;
};

void put6(Writer& w, const std::array<double, 6>& v) {
  for (double x : v) w.f64(x);
}
Put vec6(std::array<double, 6> ArmSnapshot::*field) {
  return [field](const ArmSnapshot& s, const ControllerOutputs&, Writer& w) { put6(w, s.*field); };
}
Put constant6(double c) {
  return [c](const ArmSnapshot&, const ControllerOutputs&, Writer& w) { put6(w, {c, c, c, c, c, c}); };
}
Put constant(double c) {
  return [c](const ArmSnapshot&, const ControllerOutputs&, Writer& w) { w.f64(c); };
}

// The controller's outputs. What the emulation has (joints, tool, modes, digital outputs) is
// reported; what it does not model (currents, temperatures, voltages, forces) is a documented
// constant, so a client asking for the usual full recipe gets it. URScript registers are 0:
// no program runs here.
const std::vector<OutputVar>& outputs() {
  static const std::vector<OutputVar> table = [] {
    std::vector<OutputVar> t = {
        {"timestamp", VarType::Double,
         [](const ArmSnapshot& s, const ControllerOutputs&, Writer& w) { w.f64(s.timestamp); }},
        {"target_q", VarType::Vector6D, vec6(&ArmSnapshot::target_q)},
        {"target_qd", VarType::Vector6D, vec6(&ArmSnapshot::target_qd)},
        {"target_qdd", VarType::Vector6D, constant6(0)},
        {"target_current", VarType::Vector6D, constant6(0)},
        {"target_moment", VarType::Vector6D, constant6(0)},
        {"actual_q", VarType::Vector6D, vec6(&ArmSnapshot::actual_q)},
        {"actual_qd", VarType::Vector6D, vec6(&ArmSnapshot::actual_qd)},
        {"actual_qdd", VarType::Vector6D, constant6(0)},
        {"actual_current", VarType::Vector6D, constant6(0)},
        {"actual_current_as_torque", VarType::Vector6D, constant6(0)},
        {"actual_moment", VarType::Vector6D, constant6(0)},
        {"joint_control_output", VarType::Vector6D, constant6(0)},
        {"actual_TCP_pose", VarType::Vector6D, vec6(&ArmSnapshot::actual_tcp_pose)},
        {"actual_TCP_speed", VarType::Vector6D, vec6(&ArmSnapshot::actual_tcp_speed)},
        {"actual_TCP_force", VarType::Vector6D, constant6(0)},
        {"target_TCP_pose", VarType::Vector6D, vec6(&ArmSnapshot::target_tcp_pose)},
        {"target_TCP_speed", VarType::Vector6D, vec6(&ArmSnapshot::actual_tcp_speed)},
        {"ft_raw_wrench", VarType::Vector6D, constant6(0)},
        {"actual_digital_input_bits", VarType::UInt64,
         [](const ArmSnapshot&, const ControllerOutputs&, Writer& w) { w.u64(0); }},
        {"actual_digital_output_bits", VarType::UInt64,
         [](const ArmSnapshot&, const ControllerOutputs& o, Writer& w) { w.u64(o.digital_output_bits); }},
        {"joint_temperatures", VarType::Vector6D, constant6(25)},
        {"actual_execution_time", VarType::Double, constant(0)},
        {"robot_mode", VarType::Int32,
         [](const ArmSnapshot& s, const ControllerOutputs&, Writer& w) { w.u32(std::uint32_t(s.robot_mode)); }},
        {"joint_mode", VarType::Vector6Int32,
         [](const ArmSnapshot&, const ControllerOutputs&, Writer& w) {
           for (int i = 0; i < 6; ++i) w.u32(253);  // JOINT_RUNNING
         }},
        {"safety_mode", VarType::Int32,
         [](const ArmSnapshot& s, const ControllerOutputs&, Writer& w) { w.u32(std::uint32_t(s.safety_mode)); }},
        {"safety_status", VarType::Int32,
         [](const ArmSnapshot& s, const ControllerOutputs&, Writer& w) { w.u32(std::uint32_t(s.safety_mode)); }},
        {"runtime_state", VarType::UInt32,
         [](const ArmSnapshot& s, const ControllerOutputs&, Writer& w) { w.u32(s.runtime_state); }},
        {"robot_status_bits", VarType::UInt32,
         [](const ArmSnapshot& s, const ControllerOutputs&, Writer& w) { w.u32(s.robot_status_bits); }},
        {"safety_status_bits", VarType::UInt32,
         [](const ArmSnapshot& s, const ControllerOutputs&, Writer& w) { w.u32(s.safety_status_bits); }},
        {"actual_tool_accelerometer", VarType::Vector3D,
         [](const ArmSnapshot&, const ControllerOutputs&, Writer& w) { w.f64(0), w.f64(0), w.f64(0); }},
        {"speed_scaling", VarType::Double, constant(1)},
        {"target_speed_fraction", VarType::Double,
         [](const ArmSnapshot&, const ControllerOutputs& o, Writer& w) { w.f64(o.speed_slider_fraction); }},
        {"actual_momentum", VarType::Double, constant(0)},
        {"actual_main_voltage", VarType::Double, constant(48)},
        {"actual_robot_voltage", VarType::Double, constant(48)},
        {"actual_robot_current", VarType::Double, constant(0)},
        {"actual_joint_voltage", VarType::Vector6D, constant6(48)},
        {"standard_analog_input0", VarType::Double, constant(0)},
        {"standard_analog_input1", VarType::Double, constant(0)},
        {"standard_analog_output0", VarType::Double,
         [](const ArmSnapshot&, const ControllerOutputs& o, Writer& w) { w.f64(o.analog_output[0]); }},
        {"standard_analog_output1", VarType::Double,
         [](const ArmSnapshot&, const ControllerOutputs& o, Writer& w) { w.f64(o.analog_output[1]); }},
        {"payload", VarType::Double, constant(0)},
        {"payload_cog", VarType::Vector3D,
         [](const ArmSnapshot&, const ControllerOutputs&, Writer& w) { w.f64(0), w.f64(0), w.f64(0); }},
        {"payload_inertia", VarType::Vector6D, constant6(0)},
        {"output_bit_registers0_to_31", VarType::UInt32,
         [](const ArmSnapshot&, const ControllerOutputs&, Writer& w) { w.u32(0); }},
        {"output_bit_registers32_to_63", VarType::UInt32,
         [](const ArmSnapshot&, const ControllerOutputs&, Writer& w) { w.u32(0); }},
    };
    for (int i = 0; i < 48; ++i) {
      t.push_back({"output_int_register_" + std::to_string(i), VarType::Int32,
                   [](const ArmSnapshot&, const ControllerOutputs&, Writer& w) { w.u32(0); }});
      t.push_back({"output_double_register_" + std::to_string(i), VarType::Double, constant(0)});
    }
    return t;
  }();
  return table;
}

// The controller's inputs: what a client may set. Digital outputs and their masks, the speed
// slider, the analog outputs and the input registers; `lo`..`hi` is each value's range.
enum class In {
  StdMask,
  Std,
  ConfMask,
  Conf,
  ToolMask,
  Tool,
  SliderMask,
  Slider,
  AnalogMask,
  AnalogType,
  Analog,
  IntReg,
  DoubleReg,
  BitRegsLow,
  BitRegsHigh,
  Wrench
};
struct InputVar {
  std::string name;
  VarType type;
  In kind;
  int arg;
  double lo, hi;
};

const std::vector<InputVar>& inputs() {
  static const std::vector<InputVar> table = [] {
    std::vector<InputVar> t = {
        {"standard_digital_output_mask", VarType::UInt8, In::StdMask, 0, 0, 255},
        {"standard_digital_output", VarType::UInt8, In::Std, 0, 0, 255},
        {"configurable_digital_output_mask", VarType::UInt8, In::ConfMask, 0, 0, 255},
        {"configurable_digital_output", VarType::UInt8, In::Conf, 0, 0, 255},
        {"tool_digital_output_mask", VarType::UInt8, In::ToolMask, 0, 0, 3},
        {"tool_digital_output", VarType::UInt8, In::Tool, 0, 0, 3},
        {"speed_slider_mask", VarType::UInt32, In::SliderMask, 0, 0, 1},
        {"speed_slider_fraction", VarType::Double, In::Slider, 0, 0, 1},
        {"standard_analog_output_mask", VarType::UInt8, In::AnalogMask, 0, 0, 3},
        {"standard_analog_output_type", VarType::UInt8, In::AnalogType, 0, 0, 3},
        {"standard_analog_output_0", VarType::Double, In::Analog, 0, 0, 1},
        {"standard_analog_output_1", VarType::Double, In::Analog, 1, 0, 1},
        {"input_bit_registers0_to_31", VarType::UInt32, In::BitRegsLow, 0, 0, 4294967295.0},
        {"input_bit_registers32_to_63", VarType::UInt32, In::BitRegsHigh, 0, 0, 4294967295.0},
        {"external_force_torque", VarType::Vector6D, In::Wrench, 0, -1e6, 1e6},
    };
    for (int i = 0; i < 48; ++i) {
      t.push_back(
          {"input_int_register_" + std::to_string(i), VarType::Int32, In::IntReg, i, -2147483648.0, 2147483647.0});
      t.push_back({"input_double_register_" + std::to_string(i), VarType::Double, In::DoubleReg, i, -1e300, 1e300});
    }
    return t;
  }();
  return table;
}

template <typename Table>
Recipe recipe_of(const Table& table, const std::string& names) {
  static const auto index = [&table] {
    std::unordered_map<std::string, int> m;
    for (std::size_t i = 0; i < table.size(); ++i) m[table[i].name] = int(i);
    return m;
  }();
  Recipe r;
  std::stringstream ss(names);
  for (std::string name; std::getline(ss, name, ',');) {
    while (!name.empty() && (name.back() == ' ' || name.back() == '\0')) name.pop_back();
    while (!name.empty() && name.front() == ' ') name.erase(0, 1);
    const auto it = index.find(name);
    r.vars.push_back(it == index.end() ? -1 : it->second);
  }
  return r;
}

int scalars(VarType t) {
  return t == VarType::Vector6D || t == VarType::Vector6Int32 ? 6 : t == VarType::Vector3D ? 3 : 1;
}

}  // namespace

bool Recipe::valid() const {
  if (vars.empty()) return false;
  for (int v : vars)
    if (v < 0) return false;
  return true;
}

Recipe output_recipe(const std::string& names) { return recipe_of(outputs(), names); }
Recipe input_recipe(const std::string& names) { return recipe_of(inputs(), names); }

std::string output_types(const Recipe& r) {
  std::string s;
  for (int v : r.vars) s += std::string(s.empty() ? "" : ",") + (v < 0 ? "NOT_FOUND" : type_name(outputs()[v].type));
  return s;
}

std::string input_types(const Recipe& r, const std::vector<bool>& in_use) {
  std::string s;
  for (std::size_t i = 0; i < r.vars.size(); ++i) {
    const int v = r.vars[i];
    s += std::string(s.empty() ? "" : ",") + (v < 0                            ? "NOT_FOUND"
                                              : i < in_use.size() && in_use[i] ? "IN_USE"
                                                                               : type_name(inputs()[v].type));
  }
  return s;
}

const std::string& input_name(int var) { return inputs()[var].name; }

void encode_outputs(const Recipe& r, const ArmSnapshot& s, const ControllerOutputs& o, Writer& w) {
  for (int v : r.vars) outputs()[v].put(s, o, w);
}

std::vector<double> decode_inputs(const Recipe& r, Reader& in, std::string& why) {
  std::vector<double> values;
  for (int v : r.vars) {
    const InputVar& var = inputs()[v];
    for (int k = 0; k < scalars(var.type); ++k) {
      double x;
      switch (var.type) {
        case VarType::Double:
        case VarType::Vector6D:
        case VarType::Vector3D:
          x = in.f64();
          break;
        case VarType::Int32:
          x = double(std::int32_t(in.u32()));
          break;
        default:
          x = double(in.un(type_size(var.type) / scalars(var.type)));
      }
      if (why.empty() && !(x >= var.lo && x <= var.hi)) {
        std::ostringstream m;
        m << var.name << " = " << x << " is outside its range [" << var.lo << ", " << var.hi << "]";
        why = m.str();
      }
      values.push_back(x);
    }
  }
  if (in.short_read)
    why = "the data package is shorter than its input recipe";
  else if (in.at != in.n)
    why = "the data package is longer than its input recipe";
  return values;
}

void apply_inputs(const Recipe& r, const std::vector<double>& values, ControllerOutputs& o) {
  std::uint64_t mask[3] = {0, 0, 0}, bits[3] = {0, 0, 0};
  bool slider = false, analog_mask_given = false;
  std::uint64_t analog_mask = 0;
  double slider_value = o.speed_slider_fraction;
  std::array<double, 2> analog = o.analog_output;
  std::size_t at = 0;
  for (int v : r.vars) {
    const InputVar& var = inputs()[v];
    const double x = values[at];
    switch (var.kind) {
      case In::StdMask:
        mask[0] = std::uint64_t(x);
        break;
      case In::Std:
        bits[0] = std::uint64_t(x);
        break;
      case In::ConfMask:
        mask[1] = std::uint64_t(x);
        break;
      case In::Conf:
        bits[1] = std::uint64_t(x);
        break;
      case In::ToolMask:
        mask[2] = std::uint64_t(x);
        break;
      case In::Tool:
        bits[2] = std::uint64_t(x);
        break;
      case In::SliderMask:
        slider = x != 0;
        break;
      case In::Slider:
        slider_value = x;
        break;
      case In::AnalogMask:
        analog_mask = std::uint64_t(x), analog_mask_given = true;
        break;
      case In::Analog:
        analog[var.arg] = x;
        break;
      case In::IntReg:
        o.int_register[var.arg] = std::int32_t(x);
        break;
      case In::DoubleReg:
        o.double_register[var.arg] = x;
        break;
      case In::BitRegsLow:
        o.bit_registers = (o.bit_registers & 0xffffffff00000000ull) | std::uint64_t(x);
        break;
      case In::BitRegsHigh:
        o.bit_registers = (o.bit_registers & 0xffffffffull) | std::uint64_t(x) << 32;
        break;
      case In::AnalogType:
      case In::Wrench:
        break;  // accepted; the emulation has no analog current mode and no force sensing
    }
    at += std::size_t(scalars(var.type));
  }
  const int shift[3] = {0, 8, 16};
  for (int k = 0; k < 3; ++k) {
    const std::uint64_t m = mask[k] << shift[k];
    o.digital_output_bits = (o.digital_output_bits & ~m) | ((bits[k] << shift[k]) & m);
  }
  if (slider) o.speed_slider_fraction = slider_value;
  for (int k = 0; k < 2; ++k)
    if (analog_mask_given && (analog_mask >> k & 1)) o.analog_output[k] = analog[k];
}

std::vector<std::pair<std::string, VarType>> output_variables() {
  std::vector<std::pair<std::string, VarType>> v;
  for (const auto& o : outputs()) v.emplace_back(o.name, o.type);
  return v;
}

std::vector<std::pair<std::string, VarType>> input_variables() {
  std::vector<std::pair<std::string, VarType>> v;
  for (const auto& i : inputs()) v.emplace_back(i.name, i.type);
  return v;
}

}  // namespace emu::robot::rtde
