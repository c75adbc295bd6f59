// What an entity is: a named frame with shapes and, optionally, a rigid body.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "emulator/pose.hpp"
#include "emulator/shape.hpp"

namespace emu {

using EntityId = std::uint32_t;
constexpr EntityId kNoEntity = 0;

enum class BodyType {
  Static,     // never moves; collides with dynamic bodies; on /tf_static
  Kinematic,  // moved by a device; pushes dynamic bodies, is not pushed
  Dynamic,    // moved by physics
};
const char* body_type_name(BodyType t);
bool parse_body_type(const std::string& s, BodyType& out);

struct Material {
  double friction = 0.6;          // Coulomb coefficient; a contact uses the smaller of the two
  double restitution = 0.0;       // a contact uses the larger of the two
  double rolling_friction = 0.0;  // (m) resists rolling, so balls and cylinders come to rest
};

// The plausible ranges of an entity's numbers, checked by the scene loader (with the file and
// line) and again by World::add: a runtime spawn is refused the same way as a scene line.
struct SceneLimits {
  static constexpr double coordinate = 1e4;                              // m: |x|, |y|, |z| of any position
  static constexpr double angle = 12.566370614359172;                    // rad (4 pi): |roll|, |pitch|, |yaw|
  static constexpr double min_size = 1e-5, max_size = 1e4;               // m: box sides, radii, lengths
  static constexpr double min_mass = 1e-6, max_mass = 1e6;               // kg
  static constexpr double max_friction = 100, max_rolling_friction = 1;  // -, m
  static constexpr double max_speed = 1e4, max_spin = 1e4;               // m/s, rad/s
  static constexpr int max_shapes = 65536;                               // collision shapes of one entity
};

struct EntitySpec {
  std::string name;
  std::string parent;  // empty: the world
  Pose pose;           // relative to the parent
  BodyType body = BodyType::Static;
  std::vector<Shape> shapes;  // collision geometry
  std::vector<Shape> visual;  // what rays and pictures see, if not the shapes
  bool visible = true;        // seen by rays and pictures at all
  double mass = 1.0;          // dynamic bodies: total mass, spread by volume
  Material material;
  bool sensor = false;          // overlap only, no contact forces, invisible to rays
  bool contact_events = false;  // report contact begin/end of this entity
  // Entities of one group never collide with each other, nor meet in the narrow phase: a
  // robot's links, which overlap at every joint (empty: no group).
  std::string collision_group;
  std::map<std::string, std::string> tags;  // e.g. workpiece_type, material, color
};

class World;

struct Entity {
  EntityId id = kNoEntity;
  EntitySpec spec;
  EntityId parent = kNoEntity;
  std::vector<EntityId> children;
  Pose local;                     // relative to parent (what /tf carries)
  Pose world;                     // cached world pose
  std::uint64_t moved_frame = 0;  // last frame its local pose changed
  bool static_chain = true;       // static, and every ancestor static: never moves
  const std::string& name() const { return spec.name; }

 private:
  friend class World;
  // The world's own bookkeeping, cached here so that moving an entity needs no lookups.
  void* physics = nullptr;  // its ODE side
  bool in_rays = false;     // it has a ray-mirror instance
  bool rays_stale = false;  // moved since the mirror last heard
};

struct ContactEvent {
  enum class Kind { Begin, End };
  Kind kind;
  EntityId entity;  // the entity the listener asked about
  EntityId other;
  std::string entity_name, other_name;
};

struct RayHit {
  EntityId entity = kNoEntity;
  double distance = 0;
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::Zero();
};

}  // namespace emu
