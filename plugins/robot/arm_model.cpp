#include "arm_model.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "emulator/params.hpp"

namespace emu::robot {
namespace {

Pose to_pose(const urdf::Pose& p) {
  return Pose(Vec3(p.position.x, p.position.y, p.position.z),
              Quat(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized());
}

[[noreturn]] void fail(const std::string& source, const std::string& what) { throw ConfigError(source + ": " + what); }

// One URDF geometry as an emulator shape; false for meshes we cannot load (skipped).
bool to_shape(const urdf::Geometry& g, const Pose& offset, Shape& out, const std::string& source,
              const std::string& link) {
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      out = Shape::box(Vec3(b.dim.x, b.dim.y, b.dim.z), offset);
      return true;
    }
    case urdf::Geometry::SPHERE:
      out = Shape::sphere(static_cast<const urdf::Sphere&>(g).radius, offset);
      return true;
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      out = Shape::capsule(c.radius, std::max(0.0, c.length - 2 * c.radius), offset);
      return true;
    }
    case urdf::Geometry::MESH:
      fail(source, "link '" + link + "': mesh geometry is not supported here (use boxes, cylinders, spheres)");
  }
  return false;
}

}  // namespace

ArmModel ArmModel::from_urdf(const std::string& text, const std::string& source) {
  // urdfdom prints its own complaint to the console and returns null: ours names the file.
  urdf::ModelInterfaceSharedPtr m = urdf::parseURDF(text);
  if (!m) fail(source, "not a valid URDF (see the parser's message above)");
  if (!m->getRoot()) fail(source, "URDF has no root link");
  ArmModel arm;
  arm.name_ = m->getName();
  std::map<std::string, int> link_ids;
  // Depth first from the root: parents before children; for a serial arm, the joint vector is
  // the chain's order from the base.
  std::function<void(const urdf::LinkConstSharedPtr&, int)> walk = [&](const urdf::LinkConstSharedPtr& l,
                                                                       int via_joint) {
    ArmLink link;
    link.name = l->name;
    link.parent_joint = via_joint;
    for (const auto& c : l->collision_array) {
      Shape s;
      if (c && c->geometry && to_shape(*c->geometry, to_pose(c->origin), s, source, l->name)) link.shapes.push_back(s);
    }
    for (const auto& v : l->visual_array) {
      Shape s;
      if (v && v->geometry && to_shape(*v->geometry, to_pose(v->origin), s, source, l->name)) link.visual.push_back(s);
      if (link.color.empty() && v && v->material) {
        const auto& c = v->material->color;
        link.color = std::to_string(c.r) + "," + std::to_string(c.g) + "," + std::to_string(c.b);
      }
    }
    const int id = int(arm.links_.size());
    link_ids[l->name] = id;
    arm.links_.push_back(std::move(link));
    if (via_joint >= 0) arm.joints_[via_joint].child_link = id;
    // URDF keeps child joints sorted by name; order them by child name for a stable result.
    std::vector<urdf::JointSharedPtr> children(l->child_joints.begin(), l->child_joints.end());
    for (const auto& j : children) {
      ArmJoint aj;
      aj.name = j->name;
      aj.parent_link = id;
      aj.origin = to_pose(j->parent_to_joint_origin_transform);
      aj.axis = Vec3(j->axis.x, j->axis.y, j->axis.z);
      switch (j->type) {
        case urdf::Joint::REVOLUTE:
          aj.kind = ArmJoint::Kind::Revolute;
          break;
        case urdf::Joint::CONTINUOUS:
          aj.kind = ArmJoint::Kind::Continuous;
          break;
        case urdf::Joint::PRISMATIC:
          aj.kind = ArmJoint::Kind::Prismatic;
          break;
        case urdf::Joint::FIXED:
          aj.kind = ArmJoint::Kind::Fixed;
          break;
        default:
          fail(source, "joint '" + j->name + "': only revolute, continuous, prismatic and fixed joints are supported");
      }
      if (aj.kind != ArmJoint::Kind::Fixed) {
        if (aj.axis.norm() < 1e-9) fail(source, "joint '" + j->name + "': zero axis");
        aj.axis.normalize();
        if (!j->limits && aj.kind != ArmJoint::Kind::Continuous)
          fail(source, "joint '" + j->name + "': a " +
                           std::string(aj.kind == ArmJoint::Kind::Prismatic ? "prismatic" : "revolute") +
                           " joint needs <limit>");
        if (j->limits) {
          aj.lower = j->limits->lower;
          aj.upper = j->limits->upper;
          aj.velocity = j->limits->velocity;
        }
        if (!(aj.velocity > 0))
          fail(source, "joint '" + j->name + "': <limit velocity> must be positive (the controller enforces it)");
        if (aj.limited() && !(aj.upper > aj.lower))
          fail(source, "joint '" + j->name + "': <limit> upper must exceed lower");
        aj.index = int(arm.movable_.size());
        arm.movable_.push_back(int(arm.joints_.size()));
      }
      const int jid = int(arm.joints_.size());
      arm.joints_.push_back(aj);
      walk(m->getLink(j->child_link_name), jid);
    }
  };
  walk(m->getRoot(), -1);
  return arm;
}

int ArmModel::link_index(const std::string& name) const {
  for (size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return int(i);
  return -1;
}

void ArmModel::forward(const std::vector<double>& q, std::vector<Pose>& out) const {
  out.resize(links_.size());
  out[0] = Pose();
  // links_ holds parents before children, so one pass suffices.
  for (size_t i = 1; i < links_.size(); ++i) {
    const ArmJoint& j = joints_[links_[i].parent_joint];
    Pose motion;
    if (j.index >= 0) {
      const double x = q[j.index];
      if (j.kind == ArmJoint::Kind::Prismatic)
        motion.p = j.axis * x;
      else
        motion.q = Quat(Eigen::AngleAxisd(x, j.axis));
    }
    out[i] = out[j.parent_link] * j.origin * motion;
  }
}

Pose ArmModel::link_pose(const std::vector<double>& q, int link) const {
  std::vector<Pose> all;
  forward(q, all);
  return all.at(link);
}

}  // namespace emu::robot
