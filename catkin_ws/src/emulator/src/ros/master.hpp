// Finding, or on request starting, the ROS master.
#pragma once
#include <sys/types.h>

#include <string>

namespace emu {

// Before ros::init: with --start-master, point an unset ROS_MASTER_URI / ROS_IP at loopback.
void prepare_master_env(bool start_master);
// After ros::init. Returns false with `message` set when there is no master and none could be
// started. `child` is the pid of a master we started (0 if none).
bool ensure_master(bool start_master, std::string& message, pid_t& child);
void stop_master(pid_t child);

}  // namespace emu
