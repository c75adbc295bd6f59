// blinker: a lamp that turns on and off every `period` seconds of sim time; /<name>/on
// (std_msgs/Bool, latched) and an event `blink` each time. An example of a C++ device type in a
// package of one's own.
#include <ros/ros.h>
#include <std_msgs/Bool.h>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"

namespace {

class Blinker final : public emu::Device {
 public:
  void configure(emu::DeviceContext& ctx) override {
    ctx_ = &ctx;
    period_ = ctx.params().get_double("period");
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) pub_ = nh->advertise<std_msgs::Bool>("on", 1, true);
  }
  // run time: after the emulator's reset it blinks as it did from the start
  void post_step(const emu::StepInfo& info) override {
    if (info.run_time + 1e-9 < next_) return;
    next_ += period_;
    on_ = !on_;
    ctx_->event("blink", emu::JsonFields().add("on", on_));
    if (pub_) {
      std_msgs::Bool m;
      m.data = on_;
      pub_.publish(m);
    }
  }

  void reset() override {
    next_ = 0;
    on_ = false;
  }

 private:
  emu::DeviceContext* ctx_ = nullptr;
  double period_ = 1, next_ = 0;
  bool on_ = false;
  ros::Publisher pub_;
};

}  // namespace

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<Blinker>("blinker");
  t.doc = "a lamp that blinks: /<name>/on (std_msgs/Bool, latched), event blink";
  t.params = {
      emu::ParamSpec{"period", emu::ParamType::Double, "0.5", "s of sim time between changes"}.above_zero(3600)};
  registry.add(std::move(t));
}
