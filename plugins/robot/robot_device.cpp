// robot: an arm described by URDF with its emulated low-level controller (README.md). The
// controller logic is in low_level_controller.*; this file ties it to the world (links as
// kinematic entities, the gripper, collisions) and to its interfaces: UDP, ROS and, when asked
// for, a UR controller's RTDE (rtde_*).
#include <emulator_msgs/RobotStatus.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <trajectory_msgs/JointTrajectoryPoint.h>

#include <array>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "arm_model.hpp"
#include "emulator/device.hpp"
#include "emulator/ros.hpp"
#include "emulator/workpieces.hpp"
#include "emulator/world.hpp"
#include "low_level_controller.hpp"
#include "rtde_server.hpp"
#include "udp_socket.hpp"

namespace {

using namespace emu;
using namespace emu::robot;

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class Robot final : public Device {
 public:
  void configure(DeviceContext& ctx) override {
    ctx_ = &ctx;
    const Params& p = ctx.params();
    load_arm(p);
    make_controller();
    tool_ = arm_.link_index(p.get_string("tool_link"));
    if (tool_ < 0) throw p.invalid("tool_link", "no link '" + p.get_string("tool_link") + "' in " + urdf_path_);
    grasp_size_ = p.get_vec3("grasp_size");
    grasp_offset_ = p.get_vec3("grasp_offset");
    for (const auto& n : p.get_strings("ignore_collisions")) ignored_.insert(n);
    control_rate_ = p.get_double("control_rate");
    add_links(ctx);
    if (const long port = p.get_int("udp_port"); port > 0) {
      try {
        udp_.bind(p.get_string("udp_address"), int(port));
      } catch (const std::runtime_error& e) {
        throw p.invalid("udp_port", e.what());
      }
    }
    if (const long port = p.get_int("rtde_port"); port > 0) {
      if (arm_.dof() > 6)
        throw p.invalid("rtde_port", "RTDE reports six joints; " + urdf_path_ + " has " + std::to_string(arm_.dof()));
      rtde_ = std::make_unique<rtde::Server>();
      std::string why;
      if (!rtde_->start(p.get_string("rtde_address"), int(port), why)) throw p.invalid("rtde_port", why);
    }
    if (ros::NodeHandle* nh = emu::ros_node(ctx)) advertise(*nh);
    place_links(true);
  }

  void pre_step(const StepInfo& info) override {
    if (rtde_) read_rtde();
    read_udp();
    run_control_cycles(info.dt);
    if (controller_->step(info.dt)) {
      ctx_->event("protective_stop", JsonFields().add("reason", controller_->stop_reason()));
      status_dirty_ = true;
    }
    if (controller_->clamped_this_step()) {
      ++clamped_frames_;
      if (!clamped_last_) ctx_->event("clamped", JsonFields().add("why", clamp_why_));
    }
    clamped_last_ = controller_->clamped_this_step();
    if (held_ && !ctx_->workpieces().get(held_)) held_ = 0, status_dirty_ = true;  // destroyed in the gripper
    place_links(false);
  }

  void post_step(const StepInfo& info) override {
    reply_udp(info.sim_time);
    if (rtde_) publish_rtde(info);
    if (joint_pub_) publish_joints(info.sim_time);
    if (status_dirty_ || mode_published_ != controller_->mode()) publish_status();
  }

  void on_contact(const ContactEvent& e) override {
    if (own_.count(e.other) || ignored_.count(e.other_name)) return;
    const bool tool_side = tool_side_.count(e.entity) > 0;
    if (tool_side && ctx_->workpieces().of_entity(e.other)) return;  // what a gripper is for
    if (e.kind == ContactEvent::Kind::Begin) {
      ++collisions_;
      status_dirty_ = true;
      ctx_->event("collision", JsonFields().add("link", e.entity_name).add("with", e.other_name));
    } else {
      ctx_->event("collision_end", JsonFields().add("link", e.entity_name).add("with", e.other_name));
    }
  }

  // Back at its initial joints, idle, nothing held, no client, every count at 0.
  void reset() override {
    make_controller();
    held_ = 0;
    gripper_in_ = false;
    has_client_ = has_seq_ = false;
    queue_.clear();
    replies_due_ = 0;
    cycles_ = 0;
    applied_seq_ = 0;  // the state's own sequence (state_seq_) runs on: a client may check it grows
    overrun_ = commands_ = rejected_ = dropped_ = clamped_frames_ = collisions_ = 0;
    clamped_last_ = false;
    clamp_why_.clear();
    rtde_outputs_ = {};
    tcp_last_.reset();
    place_links(true);
    publish_status();
    publish_held();
  }

  void set_fault(const std::string& fault, bool active, const Params&) override {
    if (fault == "breakdown") {
      broken_ = active;
      if (active && controller_->protective_stop("breakdown")) {
        ctx_->event("protective_stop", JsonFields().add("reason", "breakdown"));
        status_dirty_ = true;
      }
    } else if (fault == "drop") {
      gripper_failed_ = active;
      if (active && held_) {
        const std::string name = ctx_->workpieces().skin_name(held_);
        ctx_->workpieces().unfreeze(held_);
        ctx_->event("dropped", JsonFields().add("workpiece", name));
        held_ = 0;
        status_dirty_ = true;
        publish_held();
      }
    }
  }

  double read_io(const std::string& point) const override { return point == "holding" ? held_ != 0 : gripper_in_; }
  std::string write_io(const std::string&, double value) override {
    set_gripper_valve(value != 0);
    return "";
  }

  void diagnostics(DiagnosticValues& out) const override {
    out.emplace_back("mode", mode_name(controller_->mode()));
    out.emplace_back("udp_port", std::to_string(udp_.port()));
    out.emplace_back("commands", std::to_string(commands_));
    out.emplace_back("udp_dropped", std::to_string(dropped_));
    out.emplace_back("udp_overrun", std::to_string(overrun_));
    out.emplace_back("udp_dropped_by_kernel", std::to_string(udp_.kernel_drops()));
    out.emplace_back("udp_queued", std::to_string(queue_.size()));
    out.emplace_back("collisions", std::to_string(collisions_));
    out.emplace_back("held", held_ ? ctx_->workpieces().skin_name(held_) : "");
    if (rtde_) out.emplace_back("rtde_clients", std::to_string(rtde_->clients()));
  }

  // --- commands, from either interface -----------------------------------------------------
  bool apply(const std::vector<double>& targets, const std::string& via) {
    std::string why;
    // a UDP command is one control cycle of a stream (as a real arm's servo takes it); a ROS
    // target comes at whatever rate its sender has
    const double period = via == "udp" ? 1.0 / control_rate_ : 0.0;
    switch (controller_->command(targets, why, period)) {
      case LowLevelController::Verdict::Accepted:
        ++commands_;
        return true;
      case LowLevelController::Verdict::Clamped:
        ++commands_;
        clamp_why_ = why;
        return true;
      case LowLevelController::Verdict::Rejected:
        ++rejected_;
        status_dirty_ = true;
        if (rejected_ <= kLoggedRejections || rejected_ % 1000 == 0)
          ctx_->event("bad_command", JsonFields().add("via", via).add("error", why).add("rejected", long(rejected_)));
        return false;
    }
    return false;
  }

 private:
  static constexpr std::uint64_t kLoggedRejections = 10;  // then one event in a thousand

  void make_controller() {
    const Params& p = ctx_->params();
    try {
      controller_ = std::make_unique<LowLevelController>(arm_, p.get_double("acceleration"), p.get_list("initial"),
                                                         p.get_double("watchdog_timeout"));
    } catch (const std::invalid_argument& e) {
      throw p.invalid("initial", e.what());
    }
  }

  void load_arm(const Params& p) {
    namespace fs = std::filesystem;
    fs::path path = p.get_string("urdf");
    if (path.is_relative()) path = fs::path(ctx_->where().file).parent_path() / path;
    urdf_path_ = path.string();
    if (!fs::is_regular_file(path)) throw p.invalid("urdf", "no such file: " + urdf_path_);
    urdf_text_ = read_file(urdf_path_);
    try {
      arm_ = ArmModel::from_urdf(urdf_text_, urdf_path_);
    } catch (const ConfigError& e) {
      throw p.invalid("urdf", e.what());
    }
    if (arm_.dof() == 0 || arm_.dof() > size_t(udp::kMaxJoints))
      throw p.invalid("urdf", urdf_path_ + " has " + std::to_string(arm_.dof()) + " movable joints (1 to 8 supported)");
  }

  // The root link is a static entity at the device's pose; every other link a kinematic child
  // of it, placed by forward kinematics.
  void add_links(DeviceContext& ctx) {
    World& w = ctx.world();
    const auto& links = arm_.links();
    for (size_t i = 0; i < links.size(); ++i) {
      EntitySpec s;
      s.name = ctx.name() + "/" + links[i].name;
      if (i == 0) {
        s.parent = ctx.parent();
        s.pose = ctx.pose();
        if (!s.parent.empty()) s.pose = w.world_pose(w.id_of(s.parent)).inverse() * ctx.pose();
        s.body = BodyType::Static;
      } else {
        s.parent = ctx.name() + "/" + links[0].name;
        s.body = BodyType::Kinematic;
      }
      s.shapes = links[i].shapes;
      s.visual = links[i].visual;
      s.visible = !links[i].shapes.empty() || !links[i].visual.empty();
      if (!links[i].color.empty()) s.tags["rgb"] = links[i].color;
      s.tags["robot"] = ctx.name();
      s.collision_group = ctx.name();  // its links overlap at every joint: never tested against each other
      const EntityId id = w.add(s);
      link_ids_.push_back(id);
      own_.insert(id);
      if (i > 0 && !links[i].shapes.empty()) ctx.listen_contacts(id);
    }
    // The tool side: the tool link and what is rigidly fixed to it, up to the last joint that moves.
    for (int l = tool_;;) {
      tool_side_.insert(link_ids_[l]);
      const int j = arm_.links()[l].parent_joint;
      if (j < 0) break;
      l = arm_.joints()[j].parent_link;
      if (arm_.joints()[j].index >= 0) {
        tool_side_.insert(link_ids_[l]);
        break;
      }
    }
  }

  void place_links(bool always) {
    const std::vector<double> q = controller_->positions();
    if (!always && q == placed_q_) return;
    placed_q_ = q;
    arm_.forward(q, link_poses_);
    World& w = ctx_->world();
    for (size_t i = 1; i < link_ids_.size(); ++i) w.set_local_pose(link_ids_[i], link_poses_[i]);
  }

  // --- UDP ------------------------------------------------------------------------------------
  // Datagrams in: checked at once, then queued for the controller's cycles. A real controller
  // takes one command per control cycle; queueing absorbs the network's and the frames' jitter
  // (two commands in one frame, none in the next), so a smooth trajectory stays smooth.
  void read_udp() {
    if (!udp_.open()) return;
    for (const Datagram& d : udp_.drain()) {
      udp::Command c;
      std::string why;
      if (d.truncated || !udp::decode(d.data.data(), d.data.size(), c, why)) {
        drop(d, why.empty() ? "oversized packet" : why);
        continue;
      }
      // A new sender (a restarted motion controller) starts its own sequence.
      if (!has_client_ || !same_address(client_, d.from)) {
        has_client_ = true;
        client_ = d.from;
        has_seq_ = false;
        queue_.clear();
        ctx_->event("udp_client", JsonFields().add("address", address_str(d.from)));
      }
      if (c.joints != arm_.dof()) {
        ++replies_due_;  // a well-formed packet is answered, applied or not: the state says why
        drop(d, "joint count " + std::to_string(c.joints) + ", the robot has " + std::to_string(arm_.dof()));
        continue;
      }
      if (has_seq_ && c.seq <= last_seq_) {
        ++replies_due_;
        drop(d, "out of order: sequence " + std::to_string(c.seq) + " after " + std::to_string(last_seq_));
        continue;
      }
      has_seq_ = true;
      last_seq_ = c.seq;
      queue_.push_back(c);
      if (queue_.size() > kMaxQueued) {  // the client runs ahead of the control rate
        queue_.pop_front();
        ++overrun_;
        ++replies_due_;
      }
    }
  }

  // Each control cycle may take one queued command. Cycles are counted like tokens: one that
  // found no command (it came a little late) is kept for the next frame, up to kBurst, so a
  // late command costs no lasting latency; a client running steadily ahead fills the queue.
  void run_control_cycles(double dt) {
    cycles_ = std::min(cycles_ + dt * control_rate_, kBurst);
    while (cycles_ >= 1 - 1e-9 && !queue_.empty()) {
      cycles_ -= 1;
      const udp::Command c = queue_.front();
      queue_.pop_front();
      ++replies_due_;
      if (apply(std::vector<double>(c.target.begin(), c.target.begin() + arm_.dof()), "udp"))
        applied_seq_ = c.seq;
      else
        ++dropped_;
    }
  }

  void drop(const Datagram& d, const std::string& why) {
    ++dropped_;
    status_dirty_ = true;
    if (dropped_ <= kLoggedRejections || dropped_ % 1000 == 0)
      ctx_->event("udp_dropped",
                  JsonFields().add("from", address_str(d.from)).add("why", why).add("dropped", long(dropped_)));
  }

  void reply_udp(double sim_time) {
    if (!replies_due_) return;
    udp::State s;
    s.joints = std::uint16_t(arm_.dof());
    s.applied_seq = applied_seq_;
    s.mode = controller_->mode();
    s.flags = controller_->clamped_this_step() ? 1u : 0u;
    s.sim_time = sim_time;
    const auto q = controller_->positions(), v = controller_->velocities();
    for (size_t i = 0; i < q.size(); ++i) s.position[i] = q[i], s.velocity[i] = v[i];
    // every command that was not applied: refused, overrun by later ones, or lost in the kernel
    s.dropped = std::uint32_t(dropped_ + overrun_ + udp_.kernel_drops());
    s.clamped_frames = std::uint32_t(clamped_frames_);
    std::array<std::uint8_t, udp::kStateSize> buf;
    for (; replies_due_ > 0; --replies_due_) {
      s.seq = ++state_seq_;
      udp::encode(s, buf);
      udp_.send(client_, buf.data(), buf.size());
    }
  }

  // --- RTDE ------------------------------------------------------------------------------------
  // What clients wrote since the last frame, applied in order; standard digital output 0 is the
  // gripper's valve, as it is wired on a UR arm's control box.
  void read_rtde() {
    for (const rtde::Note& n : rtde_->take_notes()) {
      JsonFields f;
      f.add("via", "rtde").add("client", n.client);
      if (!n.why.empty()) f.add("error", n.why);
      ctx_->event(n.event, f);
    }
    for (const rtde::InputPackage& in : rtde_->take_inputs()) {
      rtde::apply_inputs(in.recipe, in.values, rtde_outputs_);
      set_gripper_valve(rtde_outputs_.digital_output_bits & 1);
    }
  }

  void publish_rtde(const StepInfo& info) {
    if (!rtde_->streaming()) {
      tcp_last_.reset(), target_last_.clear();  // the speeds start afresh with the next client
      return;
    }
    rtde::ArmSnapshot s;
    s.timestamp = info.sim_time;
    const auto q = controller_->positions(), v = controller_->velocities(), t = controller_->targets();
    for (size_t i = 0; i < q.size(); ++i) {
      s.actual_q[i] = q[i], s.actual_qd[i] = v[i], s.target_q[i] = t[i];
      s.target_qd[i] = target_last_.size() == t.size() && info.dt > 0 ? (t[i] - target_last_[i]) / info.dt : 0;
    }
    target_last_ = t;
    const Pose tcp = link_poses_[size_t(tool_)];  // in the base link's frame, as UR reports it
    s.actual_tcp_pose = ur_pose(tcp);
    if (tcp_last_ && info.dt > 0) {
      const Vec3 lin = (tcp.p - tcp_last_->p) / info.dt;
      const Eigen::AngleAxisd turn(tcp.q * tcp_last_->q.conjugate());
      const Vec3 ang = turn.axis() * turn.angle() / info.dt;
      s.actual_tcp_speed = {lin.x(), lin.y(), lin.z(), ang.x(), ang.y(), ang.z()};
    }
    tcp_last_ = tcp;
    arm_.forward(t, target_poses_);
    s.target_tcp_pose = ur_pose(target_poses_[size_t(tool_)]);
    const Mode m = controller_->mode();
    s.runtime_state = m == Mode::Running ? 2 : m == Mode::ProtectiveStop ? 4 : 1;  // PLAYING, PAUSED, STOPPED
    s.robot_status_bits = 1u | (m == Mode::Running ? 2u : 0u);                     // power on, program running
    s.safety_mode = broken_ ? 9 : m == Mode::ProtectiveStop ? 3 : 1;               // FAULT, PROTECTIVE_STOP, NORMAL
    s.safety_status_bits = broken_ ? 1u << 9 : m == Mode::ProtectiveStop ? 1u << 2 : 1u;
    rtde_->publish(s, rtde_outputs_);
  }

  // x, y, z and the rotation vector (axis times angle), UR's pose format
  static std::array<double, 6> ur_pose(const Pose& p) {
    const Eigen::AngleAxisd r(p.q);
    const Vec3 rv = r.axis() * r.angle();
    return {p.p.x(), p.p.y(), p.p.z(), rv.x(), rv.y(), rv.z()};
  }

  // --- ROS -------------------------------------------------------------------------------------
  void advertise(ros::NodeHandle& nh) {
    nh.setParam("robot_description", urdf_text_);
    joint_pub_ = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
    status_pub_ = nh.advertise<emulator_msgs::RobotStatus>("status", 1, true);
    held_pub_ = nh.advertise<std_msgs::String>("gripper/state", 1, true);
    cmd_sub_ = nh.subscribe<trajectory_msgs::JointTrajectoryPoint>(
        "joint_command", 10,
        [this](const trajectory_msgs::JointTrajectoryPoint::ConstPtr& m) { apply(m->positions, "ros"); });
    using Trig = std_srvs::Trigger;
    auto service = [&](const std::string& name, bool (Robot::*f)(std::string&)) {
      services_.push_back(
          nh.advertiseService<Trig::Request, Trig::Response>(name, [this, f](Trig::Request&, Trig::Response& r) {
            r.success = (this->*f)(r.message);
            return true;
          }));
    };
    service("reset", &Robot::reset_stop);
    service("gripper/grasp", &Robot::grasp);
    service("gripper/release", &Robot::release);
    for (size_t i = 0; i < arm_.dof(); ++i) joint_msg_.name.push_back(arm_.joint_of_dof(i).name);
    publish_status();
    publish_held();
  }

  void publish_joints(double t) {
    joint_msg_.header.stamp = ros::Time(t);
    joint_msg_.position = controller_->positions();
    joint_msg_.velocity = controller_->velocities();
    joint_pub_.publish(joint_msg_);
  }

  void publish_status() {
    status_dirty_ = false;
    mode_published_ = controller_->mode();
    if (!status_pub_) return;
    emulator_msgs::RobotStatus m;
    m.mode = mode_name(controller_->mode());
    m.reason = controller_->stop_reason();
    m.commands = std::uint32_t(commands_);
    m.rejected = std::uint32_t(rejected_);
    m.udp_dropped = std::uint32_t(dropped_);
    m.udp_overrun = std::uint32_t(overrun_);
    m.udp_dropped_by_kernel = std::uint32_t(udp_.kernel_drops());
    m.clamped_frames = std::uint32_t(clamped_frames_);
    m.collisions = std::uint32_t(collisions_);
    m.held = held_ ? ctx_->workpieces().skin_name(held_) : "";
    status_pub_.publish(m);
  }

  void publish_held() {
    if (!held_pub_) return;
    std_msgs::String m;
    m.data = held_ ? ctx_->workpieces().skin_name(held_) : "";
    held_pub_.publish(m);
  }

  bool reset_stop(std::string& message) {
    if (broken_) {
      message = "broken down: the protective stop stays until the arm is repaired (the fault ends)";
      ctx_->event("bad_command", JsonFields().add("command", "reset").add("error", message));
      return false;
    }
    const bool ok = controller_->reset(message);
    if (ok)
      ctx_->event("reset");
    else
      ctx_->event("bad_command", JsonFields().add("command", "reset").add("error", message));
    has_seq_ = false;  // the client may start a new sequence
    queue_.clear();
    status_dirty_ = true;
    return ok;
  }

  // --- the gripper ---------------------------------------------------------------------------
  // The gripper's valve is a level, whether the gripper_closed IO point or RTDE's digital output
  // 0 sets it: closing grasps what is in the grasp volume (or closes on nothing: grasp_failed),
  // opening lets go.
  void set_gripper_valve(bool close) {
    if (close == gripper_in_) return;
    gripper_in_ = close;
    std::string message;
    if (close && !held_) grasp(message);
    if (!close && held_) release(message);
  }

  // The workpiece whose origin lies in the grasp volume, nearest its centre; 0 if none.
  std::uint32_t in_grasp_volume() const {
    const World& w = ctx_->world();
    const Pose tool = w.world_pose(link_ids_[tool_]);
    const Pose inv = tool.inverse();
    WorkpieceManager& wp = ctx_->workpieces();
    std::uint32_t best = 0;
    double best_d = 1e300;
    for (std::uint32_t id : wp.ids()) {
      const auto* piece = wp.get(id);
      const EntityId e = piece->body ? piece->body : piece->skin;
      if (!e) continue;
      const Vec3 local = inv * w.world_pose(e).p - grasp_offset_;
      if ((local.cwiseAbs().array() > grasp_size_.array() / 2).any()) continue;
      if (local.norm() < best_d) best_d = local.norm(), best = id;
    }
    return best;
  }

  bool grasp(std::string& message) {
    if (held_) {
      message = "already holding " + ctx_->workpieces().skin_name(held_);
      ctx_->event("bad_command", JsonFields().add("command", "grasp").add("error", message));
      return false;
    }
    const std::uint32_t id = gripper_failed_ ? 0 : in_grasp_volume();
    if (gripper_failed_) {
      message = "the gripper does not close (a gripper fault)";
      ctx_->event("grasp_failed", JsonFields().add("error", message));
      return false;
    }
    if (!id) {
      message = "no workpiece in the grasp volume of " + ctx_->name() + "/" + arm_.links()[tool_].name;
      ctx_->event("grasp_failed", JsonFields().add("error", message));
      return false;
    }
    ctx_->workpieces().freeze(id, link_ids_[tool_]);
    held_ = id;
    message = ctx_->workpieces().skin_name(id);
    ctx_->event("grasp", JsonFields().add("workpiece", message));
    status_dirty_ = true;
    publish_held();
    return true;
  }

  bool release(std::string& message) {
    if (!held_) {
      message = "the gripper holds nothing";
      ctx_->event("bad_command", JsonFields().add("command", "release").add("error", message));
      return false;
    }
    message = ctx_->workpieces().skin_name(held_);
    ctx_->event("release", JsonFields().add("workpiece", message));
    ctx_->workpieces().unfreeze(held_);
    held_ = 0;
    status_dirty_ = true;
    publish_held();
    return true;
  }

  DeviceContext* ctx_ = nullptr;
  ArmModel arm_;
  std::string urdf_path_, urdf_text_;
  std::unique_ptr<LowLevelController> controller_;
  std::vector<EntityId> link_ids_;
  std::set<EntityId> own_, tool_side_;
  std::set<std::string> ignored_;  // entities the arm may touch: its mount, fixtures
  std::vector<Pose> link_poses_;
  std::vector<double> placed_q_;
  int tool_ = -1;
  Vec3 grasp_size_, grasp_offset_;
  std::uint32_t held_ = 0;
  bool gripper_in_ = false;                       // the gripper valve: IO point gripper_closed, RTDE DO 0
  bool broken_ = false, gripper_failed_ = false;  // faults

  std::unique_ptr<rtde::Server> rtde_;
  rtde::ControllerOutputs rtde_outputs_;  // what RTDE clients have set
  std::optional<Pose> tcp_last_;          // for the TCP speed
  std::vector<double> target_last_;
  std::vector<Pose> target_poses_;

  UdpSocket udp_;
  sockaddr_in client_{};
  bool has_client_ = false, has_seq_ = false;
  std::uint32_t last_seq_ = 0, state_seq_ = 0;
  int replies_due_ = 0;
  std::deque<udp::Command> queue_;
  static constexpr size_t kMaxQueued = 3;  // more: the oldest is dropped (counted as overrun)
  // control cycles a frame may take: its own and those kept for late commands, as many as the
  // controller carries a late stream on for, so a late command takes the place of its estimate
  static constexpr double kBurst = 1 + LowLevelController::kLeadCycles;
  double control_rate_ = 125, cycles_ = 0;
  std::uint32_t applied_seq_ = 0;
  std::uint64_t overrun_ = 0;

  std::uint64_t commands_ = 0, rejected_ = 0, dropped_ = 0, clamped_frames_ = 0, collisions_ = 0;
  bool clamped_last_ = false, status_dirty_ = true;
  Mode mode_published_ = Mode::Idle;
  std::string clamp_why_;

  ros::Publisher joint_pub_, status_pub_, held_pub_;
  ros::Subscriber cmd_sub_;
  std::vector<ros::ServiceServer> services_;
  sensor_msgs::JointState joint_msg_;
};

}  // namespace

EMULATOR_REGISTER_DEVICES(registry) {
  auto t = emu::DeviceType::of<Robot>("robot");
  t.doc =
      "an arm from URDF with its low-level controller: UDP and /<name>/joint_command in, "
      "/<name>/joint_states out, watchdog and /<name>/reset, /<name>/gripper/{grasp,release}; "
      "RTDE as a UR controller speaks it (rtde_port)";
  t.params = {
      {"urdf", ParamType::String, "", "the arm's URDF file (relative to the scene file)"},
      {"tool_link", ParamType::String, "tcp", "link that grasps (its frame is the tool frame)"},
      emu::ParamSpec{"grasp_size", ParamType::Vec3, "[0.04, 0.04, 0.05]", "grasp volume (m) in the tool frame"}
          .above_zero(10),
      emu::ParamSpec{"grasp_offset", ParamType::Vec3, "[0, 0, 0]", "centre of the grasp volume in the tool frame"}.in(
          -10, 10),
      emu::ParamSpec{"initial", ParamType::DoubleList, "[]", "joint positions at start ([]: all 0)"}.in(-1e3, 1e3),
      emu::ParamSpec{"acceleration", ParamType::Double, "15.0", "joint acceleration limit (rad/s^2 or m/s^2)"}
          .above_zero(1e4),
      emu::ParamSpec{"watchdog_timeout", ParamType::Double, "0.05",
                     "s of sim time without a command before a protective stop"}
          .above_zero(3600),
      {"ignore_collisions", ParamType::StringList, "[]", "entities the links may touch without a collision event"},
      emu::ParamSpec{"control_rate", ParamType::Double, "125",
                     "control cycles per second: each takes one queued UDP command"}
          .above_zero(10000),
      emu::ParamSpec{"udp_port", ParamType::Int, "0", "UDP port of the low-level controller (0: no UDP)"}.in(0, 65535),
      {"udp_address", ParamType::String, "127.0.0.1", "address to listen on (0.0.0.0: every interface)"},
      emu::ParamSpec{"rtde_port", ParamType::Int, "0",
                     "TCP port of a UR controller's RTDE interface (0: none; a real one is on 30004)"}
          .in(0, 65535),
      {"rtde_address", ParamType::String, "127.0.0.1", "address RTDE listens on (0.0.0.0: every interface)"},
  };
  t.faults = {
      {"breakdown", "a protective stop that /<name>/reset cannot clear until the fault ends (then it can)", {}},
      {"drop", "the gripper lets go of what it holds, and grasps fail while the fault lasts", {}},
  };
  t.io_points = {
      {"gripper_closed", emu::IoType::Bool, emu::IoDirection::In, "1: close the gripper (grasp), 0: open it (release)"},
      {"holding", emu::IoType::Bool, emu::IoDirection::Out, "a workpiece is in the gripper"},
  };
  registry.add(std::move(t));
}
