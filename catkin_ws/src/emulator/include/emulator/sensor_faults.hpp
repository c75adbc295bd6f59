// The faults of a binary sensor, one piece for every sensor type that has them: stuck_on and
// stuck_off (it reports that, whatever is there) and dropout (it reports nothing: no messages,
// no events; when it comes back it says what it senses then).
#pragma once
#include <string>
#include <vector>

#include "emulator/device.hpp"

namespace emu {

class SensorFaults {
 public:
  static std::vector<FaultSpec> declared() {
    return {{"stuck_on", "reports presence, whatever is there", {}},
            {"stuck_off", "reports nothing there, whatever is", {}},
            {"dropout", "says nothing: no messages, no events (it speaks again when the fault ends)", {}}};
  }
  // true when `fault` is one of these (a device with faults of its own goes on to those)
  bool set(const std::string& fault, bool active) {
    bool* flag = fault == "stuck_on"    ? &stuck_on_
                 : fault == "stuck_off" ? &stuck_off_
                 : fault == "dropout"   ? &dropout_
                                        : nullptr;
    if (flag) *flag = active;
    return flag != nullptr;
  }
  bool reading(bool real) const { return stuck_on_ ? true : stuck_off_ ? false : real; }
  bool silent() const { return dropout_; }
  void clear() { stuck_on_ = stuck_off_ = dropout_ = false; }

 private:
  bool stuck_on_ = false, stuck_off_ = false, dropout_ = false;
};

}  // namespace emu
