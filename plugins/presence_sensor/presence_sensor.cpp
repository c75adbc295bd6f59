// presence_sensor: a sensing volume that says whether something is in it.
// Publishes /<name>/presence (std_msgs/Bool, latched) when its occupancy changes.
#include <ros/ros.h>
#include <std_msgs/Bool.h>

#include <set>

#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/sensor_faults.hpp"
#include "emulator/world.hpp"

namespace {

using namespace emu;

class PresenceSensor final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    filter_tag_ = p.get_string("filter_tag");
    if (const auto eq = filter_tag_.find('='); eq != std::string::npos) {  // key=value: that value only
      filter_value_ = filter_tag_.substr(eq + 1);
      filter_tag_ = filter_tag_.substr(0, eq);
      filter_by_value_ = true;
    }
    for (const auto& n : p.get_strings("ignore")) ignore_.insert(n);
    EntitySpec s;
    s.name = ctx.name();
    s.parent = ctx.parent();
    World& w = ctx.world();
    // Mounted on something that moves, the volume moves with it.
    const Entity* parent = s.parent.empty() ? nullptr : w.find(s.parent);
    s.body = parent && !parent->static_chain ? BodyType::Kinematic : BodyType::Static;
    s.pose = parent ? w.world_pose(parent->id).inverse() * ctx.pose() : ctx.pose();
    s.sensor = true;
    const Vec3 size = p.get_vec3("size");
    s.shapes.push_back(Shape::box(size));
    s.tags["device"] = ctx.name();
    volume_ = w.add(s);
    ctx.listen_contacts(volume_);
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) {
      pub_ = nh->advertise<std_msgs::Bool>("presence", 1, /*latch=*/true);
      publish();
    }
  }

  void on_contact(const ContactEvent& e) override {
    if (ignore_.count(e.other_name)) return;
    if (!filter_tag_.empty()) {
      const Entity* o = ctx_->world().get(e.other);
      if (o) {
        const auto tag = o->spec.tags.find(filter_tag_);
        if (tag == o->spec.tags.end() || (filter_by_value_ && tag->second != filter_value_)) return;
      }
      if (!o && !occupants_.count(e.other_name)) return;
    }
    if (e.kind == ContactEvent::Kind::Begin)
      occupants_.insert(e.other_name);
    else
      occupants_.erase(e.other_name);
    last_other_ = e.other_name;
  }

  void post_step(const StepInfo&) override {
    if (faults_.silent()) return;
    const bool now = faults_.reading(!occupants_.empty());
    if (now == present_) return;
    present_ = now;
    ctx_->event("presence",
                JsonFields().add("value", present_).add("count", long(occupants_.size())).add("entity", last_other_));
    publish();
  }

  void reset() override {
    occupants_.clear();  // the world's reset forgot every contact: they begin again
    present_ = false;
    last_other_.clear();
    publish();
  }

  void set_fault(const std::string& fault, bool active, const Params&) override { faults_.set(fault, active); }
  double read_io(const std::string&) const override { return present_; }  // presence, as it says it

  void diagnostics(DiagnosticValues& out) const override {
    out.emplace_back("present", present_ ? "true" : "false");
    std::string list;
    for (const auto& o : occupants_) list += (list.empty() ? "" : " ") + o;
    out.emplace_back("occupants", list);
  }

 private:
  void publish() {
    if (!pub_) return;
    std_msgs::Bool m;
    m.data = present_;
    pub_.publish(m);
  }

  DeviceContext* ctx_ = nullptr;
  EntityId volume_ = kNoEntity;
  std::string filter_tag_, filter_value_;
  bool filter_by_value_ = false;
  std::set<std::string> ignore_;
  std::set<std::string> occupants_;
  std::string last_other_;
  bool present_ = false;  // what it last said
  SensorFaults faults_;
  ros::Publisher pub_;
};

}  // namespace

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<PresenceSensor>("presence_sensor");
  t.doc = "box sensing volume; publishes /<name>/presence (std_msgs/Bool, latched) when occupancy changes";
  t.params = {
      emu::ParamSpec{"size", ParamType::Vec3, "[0.1, 0.1, 0.1]",
                     "extents of the box volume (m), centred on the device pose"}
          .above_zero(1e4),
      {"filter_tag", ParamType::String, "''",
       "count only entities that carry this tag (e.g. workpiece_type), or key=value (material=steel); '' counts all"},
      {"ignore", ParamType::StringList, "[]",
       "entity names never counted (e.g. the structure the sensor is mounted on)"},
  };
  t.faults = emu::SensorFaults::declared();
  t.io_points = {{"presence", emu::IoType::Bool, emu::IoDirection::Out, "something is in the volume"}};
  registry.add(std::move(t));
}
