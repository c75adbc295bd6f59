// IO points: the signals a device type has on its terminals, as a PLC sees them. A stop's
// "insert the beam" input, a sensor's "something is there" output, a chain's speed setpoint.
//
// A type declares its points with the type (DeviceType::io_points; --list-devices shows them)
// and answers them through Device::read_io and Device::write_io. A part that serves IO to the
// outside (the Modbus TCP server device) asks the core for a port to a point of any device of
// the scene (DeviceContext::io_port) and uses it on the sim thread: writes are checked against
// the declaration before the device sees them, and a refused write is an event `bad_command`
// of the device written to, as a refused ROS command is.
#pragma once
#include <string>

#include "emulator/params.hpp"

namespace emu {

enum class IoType { Bool, Int, Float };
// In: written by the PLC (an actuator's command; it reads back what was written). Out: read by
// it (a sensor, a state). InOut: both (a setpoint the device may also change itself).
enum class IoDirection { In, Out, InOut };

const char* io_type_name(IoType t);            // "bool", "int", "float"
const char* io_direction_name(IoDirection d);  // "in", "out", "in/out"

struct IoPointSpec {
  std::string name;
  IoType type;
  IoDirection direction;
  std::string doc;  // one line, with the unit
  // What a write may be (Int and Float): the device may refuse more (a scene's narrower range).
  double min = -kDefaultParamBound;
  double max = kDefaultParamBound;

  bool writable() const { return direction != IoDirection::Out; }
  IoPointSpec& in(double lo, double hi) {
    min = lo;
    max = hi;
    return *this;
  }
  // "" when `value` may be written to this point, else why not ("must be 0 or 1, not 2").
  std::string check_write(double value) const;
  std::string range_text() const;  // "in [0, 10]" for a declared range, else ""
};

// A point of one device, as a server of IO uses it. Sim thread only.
class IoPort {
 public:
  virtual ~IoPort() = default;
  virtual const IoPointSpec& spec() const = 0;
  virtual const std::string& device() const = 0;
  // The point's value at the end of the last frame, or after the last write through a port of
  // its device (bool: 0 or 1); NaN while its device is faulted or before it first ran.
  virtual double read() = 0;
  // Where read() reads from, for a server reading thousands of points a frame: a plain load
  // each instead of a call. Valid as long as the emulator; written only on the sim thread.
  virtual const double* value_slot() const = 0;
  // "" when the device took it; else why not, and an event bad_command of the device.
  virtual std::string write(double value, const std::string& via) = 0;
};

}  // namespace emu
