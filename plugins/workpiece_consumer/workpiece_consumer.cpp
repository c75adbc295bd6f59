// workpiece_consumer: a volume that destroys the workpieces that enter it (the end of a line, a
// scrap bin). Publishes /<name>/consumed (std_msgs/UInt32: the running count, latched).
#include <ros/ros.h>
#include <std_msgs/UInt32.h>

#include <set>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/workpieces.hpp"
#include "emulator/world.hpp"

namespace {

using namespace emu;

class Consumer final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Vec3 size = ctx.params().get_vec3("size");
    EntitySpec s;
    s.name = ctx.name();
    s.pose = ctx.pose();
    s.sensor = true;
    s.shapes.push_back(Shape::box(size));
    ctx.listen_contacts(ctx.world().add(s));
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      pub_ = nh->advertise<std_msgs::UInt32>("consumed", 1, true);
      publish();
    }
  }
  void on_contact(const ContactEvent& e) override {
    if (e.kind != ContactEvent::Kind::Begin) return;
    if (std::uint32_t id = ctx_->workpieces().of_entity(e.other)) due_.insert(id);
  }
  // what entered last frame goes at the start of this one (post_step reads, never changes)
  void pre_step(const StepInfo&) override {
    for (std::uint32_t id : due_) {
      const auto* w = ctx_->workpieces().get(id);
      if (!w) continue;
      const std::string type = w->type;
      ctx_->workpieces().destroy(id, "consumed by " + ctx_->name());
      ++count_;
      ctx_->event("consumed", JsonFields().add("workpiece", long(id)).add("type", type).add("count", long(count_)));
    }
    if (!due_.empty()) publish();
    due_.clear();
  }
  void reset() override {
    due_.clear();
    count_ = 0;
    publish();
  }
  void diagnostics(DiagnosticValues& out) const override { out.emplace_back("consumed", std::to_string(count_)); }

 private:
  void publish() {
    if (!pub_) return;
    std_msgs::UInt32 m;
    m.data = count_;
    pub_.publish(m);
  }
  DeviceContext* ctx_ = nullptr;
  std::set<std::uint32_t> due_;
  unsigned long count_ = 0;
  ros::Publisher pub_;
};

}  // namespace

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<Consumer>("workpiece_consumer");
  t.doc = "volume that destroys the workpieces entering it; /<name>/consumed (UInt32, latched)";
  t.params = {
      emu::ParamSpec{"size", ParamType::Vec3, "[0.5, 0.5, 0.2]", "extents of the box volume (m)"}.above_zero(1e4)};
  registry.add(std::move(t));
}
