// The embedded CPython that runs Python devices: one interpreter, on the simulation thread.
// The GIL is released while C++ runs (so rospy's threads can queue callbacks) and taken per call.
#pragma once
#include <atomic>
#include <string>
#include <vector>

#include "emulator/emulator.hpp"

namespace emu {

class PythonHost final : public FrameHooks {
 public:
  static PythonHost& instance();

  // Directories searched for device module folders: the given ones, EMULATOR_PYTHON_PATH,
  // then the repository's python_devices/.
  static std::vector<std::string> device_dirs(const std::vector<std::string>& extra);

  void start();  // idempotent
  bool started() const { return started_; }
  // Imports every device module folder under `dirs` and registers its types.
  void register_types(DeviceRegistry& registry, const std::vector<std::string>& dirs);
  // rospy inside the emulator; Python devices get ctx.ros only after this.
  void enable_ros(const std::string& node_name);
  bool ros_enabled() const { return ros_enabled_; }

  void deliver() override;  // phase 1: queued rospy callbacks
  // Python calls this (with the GIL) after queuing a callback: deliver() takes the GIL only when
  // something is queued. The free-mode wait calls it every millisecond, and an idle look cost
  // more than the lockstep clients' whole round trip.
  static void note_queued() { queued_.store(true, std::memory_order_release); }
  void shutdown();

  // Which device contexts belong to Python devices, so that faults raised in ROS callbacks
  // can be charged to them.
  void track(const std::string& name, DeviceContext* ctx) { contexts_.emplace_back(name, ctx); }

 private:
  PythonHost() = default;
  bool started_ = false;
  bool ros_enabled_ = false;
  void* saved_thread_ = nullptr;  // PyThreadState* while the GIL is released
  std::vector<std::pair<std::string, DeviceContext*>> contexts_;
  static std::atomic<bool> queued_;
};

}  // namespace emu
