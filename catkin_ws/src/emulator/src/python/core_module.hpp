// The embedded module `_emulator_core`: the world and a device's context, as Python sees them.
#pragma once
#include <pybind11/pybind11.h>

#include "emulator/device.hpp"

namespace emu {
pybind11::object make_device_handle(DeviceContext& ctx);
}
