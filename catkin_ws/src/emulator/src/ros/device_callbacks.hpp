// A device's ROS callbacks, run as its hooks are: the bridge drains all devices' callbacks at
// frame start on the sim thread, and one that throws faults its device (the plant runs on), as
// a throwing pre_step would. A faulted device's callbacks are dropped.
#pragma once
#include <memory>

#include <ros/callback_queue.h>
#include <ros/callback_queue_interface.h>

#include "emulator/device.hpp"

namespace emu {

// What a device's NodeHandle queues to: every callback wrapped, then handed to the shared queue.
class DeviceCallbacks final : public ros::CallbackQueueInterface {
 public:
  DeviceCallbacks(ros::CallbackQueue& shared, DeviceContext& device) : shared_(shared), device_(device) {}
  void addCallback(const ros::CallbackInterfacePtr& callback, uint64_t owner_id) override;
  void removeByID(uint64_t owner_id) override { shared_.removeByID(owner_id); }

 private:
  ros::CallbackQueue& shared_;
  DeviceContext& device_;
};

}  // namespace emu
