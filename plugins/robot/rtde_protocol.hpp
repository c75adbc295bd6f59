// The RTDE protocol of a UR-class controller (port 30004), the part an emulated arm speaks:
// framing, the version handshake, output and input recipes, data packages. No sockets and no
// world: the server (rtde_server.*) moves bytes, the robot device fills an ArmSnapshot each
// frame and applies what clients write to its ControllerOutputs. Unit-tested on its own.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace emu::robot::rtde {

// Package types (the protocol's one-letter codes).
enum Type : std::uint8_t {
  kRequestProtocolVersion = 'V',
  kGetControllerVersion = 'v',
  kTextMessage = 'M',
  kDataPackage = 'U',
  kSetupOutputs = 'O',
  kSetupInputs = 'I',
  kStart = 'S',
  kPause = 'P',
};

constexpr std::size_t kHeader = 3;              // uint16 size (the header included), uint8 type
constexpr std::uint32_t kControllerMajor = 5;   // an e-Series controller: 500 Hz
constexpr std::uint32_t kControllerMinor = 11;  // the version answered to "v"
constexpr double kMaxFrequency = 500;           // Hz, as an e-Series controller allows

struct Package {
  std::uint8_t type = 0;
  std::vector<std::uint8_t> payload;
};

// Cuts a byte stream into packages. A declared size below the header is a broken stream.
class FrameReader {
 public:
  void feed(const std::uint8_t* data, std::size_t n) { buf_.insert(buf_.end(), data, data + n); }
  // false: no whole package yet; `broken` is set when the stream cannot be RTDE.
  bool next(Package& out, bool& broken);

 private:
  std::vector<std::uint8_t> buf_;
  std::size_t start_ = 0;
};

std::vector<std::uint8_t> frame(std::uint8_t type, const std::vector<std::uint8_t>& payload);

// Big-endian writing, as the protocol wants.
struct Writer {
  std::vector<std::uint8_t> bytes;
  void u8(std::uint8_t v) { bytes.push_back(v); }
  void u16(std::uint16_t v);
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void f64(double v);
  void text(const std::string& s) { bytes.insert(bytes.end(), s.begin(), s.end()); }
};

// Big-endian reading; reading past the end sets `short_read` and yields 0.
struct Reader {
  const std::uint8_t* p;
  std::size_t n, at = 0;
  bool short_read = false;
  std::uint64_t un(int bytes);
  std::uint8_t u8() { return std::uint8_t(un(1)); }
  std::uint16_t u16() { return std::uint16_t(un(2)); }
  std::uint32_t u32() { return std::uint32_t(un(4)); }
  double f64();
  std::string rest();  // the package's remaining bytes, as text
};

enum class VarType { Bool, UInt8, UInt32, UInt64, Int32, Double, Vector3D, Vector6D, Vector6Int32 };
const char* type_name(VarType t);
int type_size(VarType t);  // bytes on the wire

// What the emulated controller reports, once a frame. Joints beyond an arm's count are 0.
struct ArmSnapshot {
  double timestamp = 0;  // s of sim time
  std::array<double, 6> target_q{}, target_qd{}, actual_q{}, actual_qd{};
  std::array<double, 6> actual_tcp_pose{}, actual_tcp_speed{}, target_tcp_pose{};  // [x y z rx ry rz]
  std::int32_t robot_mode = 7;                                                     // RUNNING: powered, brakes released
  std::int32_t safety_mode = 1;                                                    // NORMAL
  std::uint32_t runtime_state = 1;                                                 // STOPPED
  std::uint32_t robot_status_bits = 1;                                             // powered on
  std::uint32_t safety_status_bits = 1;                                            // normal mode
};

// What clients set through input recipes, held by the device (its sim thread).
struct ControllerOutputs {
  std::uint64_t digital_output_bits = 0;  // standard 0-7, configurable 8-15, tool 16-17
  double speed_slider_fraction = 1;
  std::array<double, 2> analog_output{};
  std::array<std::int32_t, 48> int_register{};
  std::array<double, 48> double_register{};
  std::uint64_t bit_registers = 0;  // input bit registers 0-63
};

// A recipe: indices into the output or input variable table; -1 for a name it lacks.
struct Recipe {
  std::vector<int> vars;
  double frequency = 0;  // outputs only
  bool valid() const;
};
Recipe output_recipe(const std::string& names);  // comma separated, as the client sends them
Recipe input_recipe(const std::string& names);
// The reply's type list: a type name per variable, NOT_FOUND for an unknown one, IN_USE for an
// input another client holds (`in_use[i]`).
std::string output_types(const Recipe& r);
std::string input_types(const Recipe& r, const std::vector<bool>& in_use);
const std::string& input_name(int var);

// One data package's values for an output recipe (after its recipe id).
void encode_outputs(const Recipe& r, const ArmSnapshot& s, const ControllerOutputs& o, Writer& w);
// A client's data package for an input recipe, decoded to one double per scalar, checked
// against each variable's range; empty `why` when every value may be applied.
std::vector<double> decode_inputs(const Recipe& r, Reader& in, std::string& why);
// Applied with the masks of the same package: a bit of an output changes only where its mask
// is set, as on the real controller.
void apply_inputs(const Recipe& r, const std::vector<double>& values, ControllerOutputs& o);

// The variables either table holds, with their types: for --list-devices and the docs.
std::vector<std::pair<std::string, VarType>> output_variables();
std::vector<std::pair<std::string, VarType>> input_variables();

}  // namespace emu::robot::rtde
