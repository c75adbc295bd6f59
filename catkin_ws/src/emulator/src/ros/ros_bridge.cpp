#include "ros_bridge.hpp"

#include <chrono>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <emulator_msgs/AddDevices.h>
#include <emulator_msgs/ClearFault.h>
#include <emulator_msgs/Event.h>
#include <emulator_msgs/InjectFault.h>
#include <emulator_msgs/ResetDevice.h>
#include <emulator_msgs/LockstepAck.h>
#include <emulator_msgs/Step.h>
#include <geometry_msgs/TransformStamped.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include "emulator/ros_conversions.hpp"

namespace emu {
namespace {

double wall_now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

geometry_msgs::TransformStamped transform_of(const World& w, const Entity& e, const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = e.parent ? w.get(e.parent)->name() : "world";
  t.child_frame_id = e.name();
  t.transform = to_transform_msg(e.local);
  return t;
}

std_msgs::ColorRGBA color_of(const std::map<std::string, std::string>& tags, BodyType body, bool sensor) {
  static const std::map<std::string, std::array<float, 3>> named = {
      {"red", {0.8f, 0.1f, 0.1f}},    {"green", {0.1f, 0.7f, 0.2f}},   {"blue", {0.1f, 0.3f, 0.8f}},
      {"yellow", {0.9f, 0.8f, 0.1f}}, {"orange", {0.95f, 0.5f, 0.1f}}, {"grey", {0.5f, 0.5f, 0.5f}},
      {"gray", {0.5f, 0.5f, 0.5f}},   {"white", {0.9f, 0.9f, 0.9f}},   {"black", {0.1f, 0.1f, 0.1f}}};
  std_msgs::ColorRGBA c;
  std::array<float, 3> rgb = body == BodyType::Dynamic     ? std::array<float, 3>{0.9f, 0.5f, 0.1f}
                             : body == BodyType::Kinematic ? std::array<float, 3>{0.2f, 0.4f, 0.8f}
                                                           : std::array<float, 3>{0.6f, 0.6f, 0.6f};
  auto f = tags.find("color");
  if (f != tags.end() && named.count(f->second)) rgb = named.at(f->second);
  c.r = rgb[0];
  c.g = rgb[1];
  c.b = rgb[2];
  c.a = sensor ? 0.25f : 1.0f;
  return c;
}

}  // namespace

RosBridge::RosBridge(Emulator& emu, BridgeOptions opts) : emu_(emu), opts_(opts), nh_(), pnh_("~") {
  clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 100);
  // Every rospy node under /use_sim_time takes /clock, and each message wakes every one of
  // them: with a dozen nodes, delivering it at every frame was most of a free-mode run's CPU.
  // A scene may thin /clock (clock_rate); the few nodes that need every frame (the lockstep
  // clients) remap /clock to this one, which has them all.
  frame_clock_pub_ = pnh_.advertise<rosgraph_msgs::Clock>("clock", 100);  // a ~step of 100 frames loses none
  pnh_.setParam("clock_rate", opts_.clock_rate);
  tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 100);
  tf_static_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf_static", 10, true);
  diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("scene_markers", 1, true);
  events_pub_ = pnh_.advertise<emulator_msgs::Event>("events", 1000);
  emu_.events().add_sink([this](double t, std::uint64_t frame, const std::string& device, const std::string& what,
                                const std::string& fields) {
    emulator_msgs::Event e;
    e.sim_time = t;
    e.frame = frame;
    e.device = device;
    e.event = what;
    e.fields_json = fields;
    events_pub_.publish(e);
  });
}

RosBridge::~RosBridge() {
  if (control_spinner_) control_spinner_->stop();
  if (step_spinner_) step_spinner_->stop();
}

void RosBridge::attach(Pacer& pacer) {
  pacer_ = &pacer;
  pnh_.setParam("mode", std::string(pace_mode_name(pacer.mode())));  // what a scenario test steps by
  ros::NodeHandle ctl("~");
  ctl.setCallbackQueue(&control_queue_);
  ros::NodeHandle stepper("~");
  stepper.setCallbackQueue(&step_queue_);
  // Waits for the sim thread to run the frames, on a step thread.
  control_services_.push_back(stepper.advertiseService<emulator_msgs::Step::Request, emulator_msgs::Step::Response>(
      "step", [this](emulator_msgs::Step::Request& req, emulator_msgs::Step::Response& res) {
        const std::string refused = pacer_->refuse_step(req.frames);
        if (!refused.empty()) {
          res.success = false;
          res.message = refused;
          std::uint64_t frame;
          double t;
          pacer_->step(0, 0, frame, t);  // refused too: only reads where the loop is
          res.frame = frame;
          res.sim_time = t;
          return true;
        }
        const double timeout = 60.0 + req.frames * 0.01;
        res.success = pacer_->step(req.frames, timeout, res.frame, res.sim_time);
        res.message = res.success ? "ok" : "the emulator stopped, was resumed or timed out before the frames ran";
        return true;
      }));
  // Waits for the reset and the first frame after it, on a step thread.
  control_services_.push_back(stepper.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "reset", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        res.success = pacer_->reset(60.0);
        res.message = res.success ? "reset" : "the emulator stopped or timed out before the reset was done";
        return true;
      }));
  // These run on the sim thread, between frames (phase 1), as device calls do.
  ros::NodeHandle sim("~");
  sim.setCallbackQueue(&device_queue_);
  control_services_.push_back(
      sim.advertiseService<emulator_msgs::ResetDevice::Request, emulator_msgs::ResetDevice::Response>(
          "reset_device", [this](emulator_msgs::ResetDevice::Request& req, emulator_msgs::ResetDevice::Response& res) {
            res.message = emu_.reset_device(req.device);
            res.success = res.message.empty();
            if (res.success) res.message = "reset";
            return true;
          }));
  control_services_.push_back(
      sim.advertiseService<emulator_msgs::AddDevices::Request, emulator_msgs::AddDevices::Response>(
          "add_devices", [this](emulator_msgs::AddDevices::Request& req, emulator_msgs::AddDevices::Response& res) {
            const auto added = emu_.add_devices(req.yaml, "add_devices request");
            res.added = added.names;
            res.success = added.error.empty();
            res.message = res.success ? "added " + std::to_string(added.names.size()) : added.error;
            if (!res.success)
              emu_.events().write("emulator", "bad_command",
                                  JsonFields().add("service", "add_devices").add("error", added.error));
            return true;
          }));
  control_services_.push_back(
      sim.advertiseService<emulator_msgs::InjectFault::Request, emulator_msgs::InjectFault::Response>(
          "faults/inject", [this](emulator_msgs::InjectFault::Request& req, emulator_msgs::InjectFault::Response& res) {
            res.message = emu_.inject_fault(req.device, req.fault, req.duration, req.params);
            res.accepted = res.message.empty();
            if (res.accepted)
              res.message = "'" + req.fault + "' of '" + req.device + "' begins";
            else
              emu_.events().write("emulator", "bad_command",
                                  JsonFields().add("service", "faults/inject").add("error", res.message));
            return true;
          }));
  control_services_.push_back(
      sim.advertiseService<emulator_msgs::ClearFault::Request, emulator_msgs::ClearFault::Response>(
          "faults/clear", [this](emulator_msgs::ClearFault::Request& req, emulator_msgs::ClearFault::Response& res) {
            res.message = emu_.clear_fault(req.device, req.fault);
            res.success = res.message.empty();
            if (res.success) res.message = "cleared";
            return true;
          }));
  control_services_.push_back(ctl.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "pause", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        pacer_->pause();
        res.success = true;
        res.message = "paused";
        return true;
      }));
  control_services_.push_back(ctl.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "resume", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        if (pacer_->mode() == PaceMode::Step) {
          res.success = false;
          res.message = "step mode advances only on ~step";
          return true;
        }
        pacer_->resume();
        res.success = true;
        res.message = "running";
        return true;
      }));
  control_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &control_queue_);
  control_spinner_->start();
  step_spinner_ = std::make_unique<ros::AsyncSpinner>(4, &step_queue_);
  step_spinner_->start();
}

void RosBridge::attach_lockstep(Lockstep& lockstep) {
  ros::NodeHandle ctl;
  ctl.setCallbackQueue(&lockstep_queue_);
  lockstep_sub_ = ctl.subscribe<emulator_msgs::LockstepAck>(
      "/lockstep", 100,
      [&lockstep](const emulator_msgs::LockstepAck::ConstPtr& m) {
        if (!lockstep.ack(m->client, m->done.toSec(), m->period, m->leaving, wall_now()))
          ROS_WARN_THROTTLE(5, "emulator: /lockstep from '%s' ignored: period %g is not a positive number",
                            m->client.c_str(), m->period);
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
}

void RosBridge::advertise_lockstep_udp(const std::string& host_port) {
  if (host_port.empty())
    pnh_.deleteParam("lockstep_udp");
  else
    pnh_.setParam("lockstep_udp", host_port);
}

void RosBridge::take_lockstep_acks(double max_wait_s) {
  if (max_wait_s > 0)
    lockstep_queue_.callAvailable(ros::WallDuration(max_wait_s));
  else
    lockstep_queue_.callAvailable();
}

void* RosBridge::facility(DeviceContext& device, const std::type_info& type) {
  return type == typeid(ros::NodeHandle) ? device_node(device) : nullptr;
}

ros::NodeHandle* RosBridge::device_node(DeviceContext& device) {
  auto nh = std::make_unique<ros::NodeHandle>("/" + device.name());
  device_callbacks_.push_back(std::make_unique<DeviceCallbacks>(device_queue_, device));
  nh->setCallbackQueue(device_callbacks_.back().get());
  device_nodes_.push_back(std::move(nh));
  return device_nodes_.back().get();
}

void RosBridge::deliver() { device_queue_.callAvailable(); }

void RosBridge::on_reset() {
  // what a frame would say, said now: in step mode or paused no frame follows the reset soon
  published_structure_ = emu_.world().structure_version();
  publish_tf_static();
  publish_markers();
  next_tf_refresh_ = 0;
  next_clock_ = 0;
  publish_clock(emu_.sim_time(), true);
  publish_tf(StepInfo{emu_.sim_time(), 0, emu_.frame(), 0});
  next_diag_ = 0;  // the devices' state goes out with the next frame
}

void RosBridge::idle(double max_wait_s) {
  device_queue_.callAvailable(ros::WallDuration(max_wait_s));
  // while no frame runs (paused, step mode, free mode waiting for its lockstep clients) the clock
  // is said again now and then: a node that starts meanwhile learns the time, and a controller
  // waiting for its first /clock can join the lockstep
  const double wall = wall_now();
  if (wall - last_idle_clock_wall_ > 0.1) {
    last_idle_clock_wall_ = wall;
    publish_clock(emu_.sim_time(), true);
  }
}

void RosBridge::publish_clock(double sim_time, bool every_subscriber) {
  rosgraph_msgs::Clock c;
  c.clock = ros::Time(sim_time);
  frame_clock_pub_.publish(c);
  const bool due = opts_.clock_rate <= 0 || sim_time + 1e-9 >= next_clock_;
  if (due && opts_.clock_rate > 0) next_clock_ = std::max(next_clock_ + 1.0 / opts_.clock_rate, sim_time);
  if (due || every_subscriber) clock_pub_.publish(c);
}

void RosBridge::publish(const StepInfo& info) {
  publish_clock(info.sim_time, false);
  if (emu_.world().structure_version() != published_structure_) {
    published_structure_ = emu_.world().structure_version();
    publish_tf_static();
    publish_markers();
  }
  if (opts_.tf_rate <= 0 || info.sim_time + 1e-9 >= next_tf_) {
    if (opts_.tf_rate > 0) next_tf_ = std::max(next_tf_ + 1.0 / opts_.tf_rate, info.sim_time);
    publish_tf(info);
  }
  if (info.sim_time + 1e-9 >= next_diag_) {
    next_diag_ = std::max(next_diag_ + 1.0 / opts_.diagnostics_rate, info.sim_time);
    publish_diagnostics(info);
  }
}

void RosBridge::publish_tf(const StepInfo& info) {
  if (tf_pub_.getNumSubscribers() == 0) {
    last_tf_frame_ = info.frame;
    return;  // nobody listens: do not even build the message
  }
  const World& w = emu_.world();
  tf2_msgs::TFMessage msg;
  const ros::Time stamp(info.sim_time);
  // What moved since the last publication; and, once a second of sim time, everything that can
  // move, so that a listener that joins late (or a tf buffer that forgot) knows where the
  // stationary ones are.
  const bool refresh = info.sim_time + 1e-9 >= next_tf_refresh_;
  if (refresh) next_tf_refresh_ = info.sim_time + 1.0;
  for (EntityId id : w.moving()) {
    const Entity* e = w.get(id);
    if (e->spec.body == BodyType::Static || (!refresh && e->moved_frame <= last_tf_frame_)) continue;
    msg.transforms.push_back(transform_of(w, *e, stamp));
  }
  last_tf_frame_ = info.frame;
  if (!msg.transforms.empty()) tf_pub_.publish(msg);
}

void RosBridge::publish_tf_static() {
  // Static entities never move relative to their parent; new ones re-send the whole set, as
  // tf2's static broadcaster does, because the latched message replaces the previous one.
  const World& w = emu_.world();
  tf2_msgs::TFMessage msg;
  const ros::Time stamp(emu_.sim_time());
  w.for_each([&](const Entity& e) {
    if (e.spec.body == BodyType::Static) msg.transforms.push_back(transform_of(w, e, stamp));
  });
  // REP 105's map is the scene's world: AGVs' localizers publish map -> <agv>/odom
  if (!w.find("map")) {
    geometry_msgs::TransformStamped map;
    map.header.stamp = stamp;
    map.header.frame_id = "world";
    map.child_frame_id = "map";
    map.transform.rotation.w = 1;
    msg.transforms.push_back(map);
  }
  tf_static_pub_.publish(msg);
}

void RosBridge::publish_markers() {
  const World& w = emu_.world();
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  arr.markers.push_back(clear);
  w.for_each([&](const Entity& e) {
    int idx = 0;
    for (const auto& s : e.spec.shapes) {
      visualization_msgs::Marker m;
      m.header.frame_id = e.name();
      m.ns = e.name();
      m.id = idx++;
      m.frame_locked = true;  // rviz moves it with the entity's tf frame
      m.action = visualization_msgs::Marker::ADD;
      m.pose = to_msg(s.offset);
      m.color = color_of(e.spec.tags, e.spec.body, e.spec.sensor);
      switch (s.kind) {
        case Shape::Kind::Box:
          m.type = visualization_msgs::Marker::CUBE;
          m.scale.x = s.size.x();
          m.scale.y = s.size.y();
          m.scale.z = s.size.z();
          break;
        case Shape::Kind::Sphere:
          m.type = visualization_msgs::Marker::SPHERE;
          m.scale.x = m.scale.y = m.scale.z = 2 * s.radius;
          break;
        case Shape::Kind::Cylinder:
        case Shape::Kind::Capsule:
          m.type = visualization_msgs::Marker::CYLINDER;
          m.scale.x = m.scale.y = 2 * s.radius;
          m.scale.z = s.length + (s.kind == Shape::Kind::Capsule ? 2 * s.radius : 0);
          break;
        case Shape::Kind::Mesh: {
          m.type = visualization_msgs::Marker::TRIANGLE_LIST;
          m.scale.x = m.scale.y = m.scale.z = 1;
          m.pose = to_msg(Pose());
          std::vector<float> v;
          std::vector<unsigned> ix;
          tessellate(s, v, ix);
          for (unsigned i : ix) {
            geometry_msgs::Point p;
            p.x = v[3 * i];
            p.y = v[3 * i + 1];
            p.z = v[3 * i + 2];
            m.points.push_back(p);
          }
          break;
        }
      }
      arr.markers.push_back(m);
    }
  });
  int rid = 0;
  for (const auto& r : w.regions()) {
    visualization_msgs::Marker m;
    m.header.frame_id = "world";
    m.ns = "regions";
    m.id = rid++;
    m.type = visualization_msgs::Marker::CUBE;
    m.action = visualization_msgs::Marker::ADD;
    m.pose = to_msg(r.pose);
    m.scale.x = r.size.x();
    m.scale.y = r.size.y();
    m.scale.z = r.size.z();
    m.color = color_of(r.tags, BodyType::Static, true);
    m.text = r.name;
    arr.markers.push_back(m);
  }
  markers_pub_.publish(arr);
}

void RosBridge::publish_diagnostics(const StepInfo& info) {
  using diagnostic_msgs::DiagnosticStatus;
  using diagnostic_msgs::KeyValue;
  auto kv = [](const std::string& k, const std::string& v) {
    KeyValue x;
    x.key = k;
    x.value = v;
    return x;
  };
  diagnostic_msgs::DiagnosticArray arr;
  arr.header.stamp = ros::Time(info.sim_time);
  auto& st = emu_.stats();
  const double wall = wall_now();
  DiagnosticStatus core;
  core.name = "emulator: core";
  core.hardware_id = "emulator";
  core.level = DiagnosticStatus::OK;
  core.message = "running";
  const double frames = double(info.frame - last_diag_frame_);
  const double rtf = (last_diag_wall_ > 0 && wall > last_diag_wall_)
                         ? (info.sim_time - last_diag_time_) / (wall - last_diag_wall_)
                         : 0;
  core.values.push_back(kv("frame", std::to_string(info.frame)));
  core.values.push_back(kv("sim_time", std::to_string(info.sim_time)));
  core.values.push_back(kv("frame_ms_last", std::to_string(st.last_ms)));
  core.values.push_back(kv("frame_ms_mean", std::to_string(st.frames ? st.sum_ms / st.frames : 0)));
  core.values.push_back(kv("frame_ms_max", std::to_string(st.max_ms)));
  core.values.push_back(kv("overruns", std::to_string(st.overruns)));
  core.values.push_back(kv("real_time_factor", std::to_string(rtf)));
  core.values.push_back(kv("frames_since_last_report", std::to_string(long(frames))));
  core.values.push_back(kv("entities", std::to_string(emu_.world().entity_count())));
  core.values.push_back(kv("moving_entities", std::to_string(emu_.world().moving_count())));
  core.values.push_back(kv("devices", std::to_string(emu_.device_count())));
  core.values.push_back(kv("events", std::to_string(emu_.events().count())));
  if (st.overruns > 0) {
    core.level = DiagnosticStatus::WARN;
    core.message = std::to_string(st.overruns) + " overruns";
  }
  arr.status.push_back(core);
  int faulted = 0;
  for (auto& d : emu_.device_infos()) {
    DiagnosticStatus s;
    s.name = "emulator: " + d.name;
    s.hardware_id = d.name;
    s.level = d.faulted || !d.faults.empty() ? DiagnosticStatus::ERROR : DiagnosticStatus::OK;
    s.message = d.faulted ? "faulted: " + d.fault : "ok";
    if (!d.faulted && !d.faults.empty()) {
      s.message = "fault:";
      for (const auto& f : d.faults) s.message += " " + f;
    }
    faulted += d.faulted;
    s.values.push_back(kv("type", d.type));
    s.values.push_back(kv("calls", std::to_string(d.calls)));
    s.values.push_back(kv("busy_ms", std::to_string(d.busy_ms)));
    for (auto& [k, v] : d.values) s.values.push_back(kv(k, v));
    arr.status.push_back(s);
  }
  if (faulted) arr.status[0].values.push_back(kv("faulted_devices", std::to_string(faulted)));
  diag_pub_.publish(arr);
  last_diag_frame_ = info.frame;
  last_diag_time_ = info.sim_time;
  last_diag_wall_ = wall;
}

}  // namespace emu
