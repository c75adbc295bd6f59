// The ROS layer on top of the core: device node handles on one callback queue drained at frame
// start, the control services (~step, ~pause, ~resume) on a thread of their own, and the
// publications of phase 6: /clock, /tf, /tf_static, /diagnostics, scene markers, events.
#pragma once
#include <memory>
#include <vector>

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include "emulator/emulator.hpp"
#include "device_callbacks.hpp"
#include "emulator/pacer.hpp"

namespace emu {

struct BridgeOptions {
  double tf_rate = 50;          // per second of sim time; 0: every frame
  double clock_rate = 0;        // /clock per second of sim time; 0: every frame
  double diagnostics_rate = 1;  // per second of sim time
};

class RosBridge final : public FrameHooks {
 public:
  RosBridge(Emulator& emu, BridgeOptions opts);
  ~RosBridge() override;
  void attach(Pacer& pacer);  // control services need the pacer
  // Free mode: acks on /lockstep (emulator_msgs/LockstepAck) feed `lockstep`, on the control
  // thread, so they arrive while the sim thread waits for them.
  void attach_lockstep(Lockstep& lockstep);
  // The sim thread takes the lockstep acks itself while it waits for them (no spinner thread
  // between the ack and the next frame: one wakeup less a frame); waits at most max_wait_s.
  void take_lockstep_acks(double max_wait_s);
  // Names the UDP lockstep endpoint ("host:port") in ~lockstep_udp; empty: deletes the parameter,
  // so that a client does not take an earlier run's port.
  void advertise_lockstep_udp(const std::string& host_port);
  void* facility(DeviceContext& device, const std::type_info& type) override;  // a ros::NodeHandle
  void deliver() override;
  void on_reset() override;
  void publish(const StepInfo& info) override;
  void idle(double max_wait_s);  // while paused: keep serving device calls

 private:
  ros::NodeHandle* device_node(DeviceContext& device);
  void publish_tf(const StepInfo& info);
  void publish_tf_static();
  void publish_markers();
  void publish_diagnostics(const StepInfo& info);

  Emulator& emu_;
  BridgeOptions opts_;
  Pacer* pacer_ = nullptr;
  ros::CallbackQueue device_queue_;
  ros::CallbackQueue control_queue_;
  ros::CallbackQueue lockstep_queue_;  // served by the sim thread (take_lockstep_acks)
  // ~step calls wait for their frames: on threads of their own, so that pause, resume and the
  // lockstep acks are never queued behind one
  ros::CallbackQueue step_queue_;
  std::unique_ptr<ros::AsyncSpinner> control_spinner_, step_spinner_;
  std::vector<std::unique_ptr<DeviceCallbacks>> device_callbacks_;
  std::vector<std::unique_ptr<ros::NodeHandle>> device_nodes_;
  ros::NodeHandle nh_, pnh_;
  void publish_clock(double sim_time, bool every_subscriber);

  ros::Publisher clock_pub_, frame_clock_pub_, tf_pub_, tf_static_pub_, diag_pub_, markers_pub_, events_pub_;
  std::vector<ros::ServiceServer> control_services_;
  ros::Subscriber lockstep_sub_;
  std::uint64_t last_tf_frame_ = 0;
  double next_tf_ = 0, next_diag_ = 0, next_tf_refresh_ = 0, next_clock_ = 0;
  std::uint64_t published_structure_ = ~0ull;
  double last_diag_time_ = 0;
  std::uint64_t last_diag_frame_ = 0;
  double last_diag_wall_ = 0;
  double last_idle_clock_wall_ = 0;
};

}  // namespace emu
