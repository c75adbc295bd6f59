// What --list-devices prints: every loadable device type with its parameters, as text for a
// terminal or (--markdown) as the tables the device READMEs include between markers, so a test
// can tell when a README's table no longer says what the binary declares.
#pragma once
#include <string>

#include "emulator/device.hpp"

namespace emu {

std::string device_list_text(const DeviceRegistry& reg);
// One block per type: "<!-- device: NAME -->", a heading line, the parameter table, "<!-- end device -->".
std::string device_list_markdown(const DeviceRegistry& reg);
std::string device_markdown(const DeviceType& type);

}  // namespace emu
