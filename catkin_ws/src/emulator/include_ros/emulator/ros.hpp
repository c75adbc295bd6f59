// The ROS side of the device contract: what a device plugin uses of ROS. The core's headers
// (include/) know no ROS; this folder (include_ros/) is the bridge's, and only targets that link
// ROS see it.
#pragma once
#include <ros/node_handle.h>

#include "emulator/device.hpp"

namespace emu {

// The device's node handle (namespace /<name>; its callbacks are delivered at frame start on the
// sim thread, and one that throws faults the device), or nullptr when the emulator runs without
// ROS (unit and integration tests, --no-ros).
inline ros::NodeHandle* ros_node(DeviceContext& ctx) { return ctx.facility<ros::NodeHandle>(); }

}  // namespace emu
