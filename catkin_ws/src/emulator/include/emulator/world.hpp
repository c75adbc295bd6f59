// The world: entities on ODE, sensing volumes, contact begin/end, and an Embree mirror for rays.
// No ROS in here: the world is stepped and inspected by plain C++ (and by the tests).
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "emulator/entity.hpp"
#include "emulator/entity_table.hpp"
#include "emulator/ray_view.hpp"

namespace emu {

struct PhysicsSettings {
  Vec3 gravity = Vec3(0, 0, -9.81);
  double physics_dt = 0.002;   // one ODE step (s)
  int max_contacts = 8;        // per geom pair
  int solver_iterations = 20;  // of ODE's QuickStep (more: stiffer stacks, slower steps)
  double erp = 0.2;
  double cfm = 1e-5;
  double static_extent = 200;  // half size (m) of the region indexed for static geometry
  bool auto_disable = true;    // let ODE put resting bodies to sleep
};

// A named region of the floor or space (buffer area, task area, ...): a box volume, no physics.
struct Region {
  std::string name;
  Pose pose;
  Vec3 size = Vec3(1, 1, 0.1);
  std::map<std::string, std::string> tags;
  bool contains(const Vec3& world_point) const;
};

class RayMirror;

// ODE reported an error (its own checks failed): thrown from ODE's error and debug handlers,
// which would otherwise abort the process. A device whose call caused it is faulted; one in the
// physics step means the world can no longer be trusted.
class PhysicsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Why `spec` cannot be added (a number out of SceneLimits, no shapes for a dynamic body...), or "".
std::string check_entity_spec(const EntitySpec& spec);

class World : public RayView {
 public:
  explicit World(const PhysicsSettings& settings = PhysicsSettings());
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Entities. add() throws std::invalid_argument with the entity name for a bad spec.
  EntityId add(const EntitySpec& spec);
  void remove(EntityId id);  // and its children
  const Entity* get(EntityId id) const;
  const Entity* find(const std::string& name) const;
  EntityId id_of(const std::string& name) const;  // kNoEntity if none
  // `id` is `root` or hangs below it (what rides on a vehicle, a robot's links under its base).
  bool is_within(EntityId id, EntityId root) const;
  size_t entity_count() const { return entities_.size(); }
  size_t moving_count() const { return moving_.size(); }             // not static: kinematic, dynamic, riders
  const std::vector<EntityId>& moving() const { return moving_; }    // sorted by id
  void for_each(const std::function<void(const Entity&)>& f) const;  // in creation order

  // Poses. Moving a static entity throws: make it kinematic to move it.
  void set_local_pose(EntityId id, const Pose& local);
  void set_world_pose(EntityId id, const Pose& world);
  const Pose& world_pose(EntityId id) const;
  void set_velocity(EntityId id, const Vec3& linear, const Vec3& angular);
  Vec3 linear_velocity(EntityId id) const;
  Vec3 angular_velocity(EntityId id) const;
  bool is_awake(EntityId id) const;  // dynamic bodies: not put to sleep by ODE
  // A dynamic body out of service (a pooled body): no dynamics, no collisions, not synced.
  void set_active(EntityId id, bool active);
  bool is_active(EntityId id) const;
  // What its shapes touch right now, by a collision query (no physics step needed).
  std::vector<EntityId> touching_now(EntityId id) const;
  // How deep its shapes reach into any other entity's right now (m, 0 if none: resting on a
  // surface is 0), and which one: a body spawned inside the floor is found before ODE flings it.
  struct Overlap {
    double depth = 0;
    EntityId other = kNoEntity;
  };
  Overlap deepest_overlap(EntityId id) const;
  // Called before an entity (and its subtree) is removed.
  void add_remove_listener(std::function<void(EntityId)> f) { remove_listeners_.push_back(std::move(f)); }

  const PhysicsSettings& settings() const { return settings_; }
  std::vector<EntityId> overlaps(EntityId id) const;  // what touches or lies in it now (sorted)
  void set_contact_events(EntityId id, bool on);

  // Rays against every non-sensor entity with shapes. direction need not be normalized.
  std::optional<RayHit> raycast(const Vec3& origin, const Vec3& direction, double max_distance,
                                EntityId ignore = kNoEntity) const;
  std::vector<std::optional<RayHit>> raycast_batch(const std::vector<Vec3>& origins,
                                                   const std::vector<Vec3>& directions, double max_distance,
                                                   const RaySkip* skip = nullptr) const override;
  // The geometry as it stands now, for casting from any thread while the world moves on (it
  // shares the shapes' BVHs with the world: building it costs one instance per entity).
  std::shared_ptr<const RayView> freeze_rays() const;

  // Regions (no physics).
  void add_region(const Region& r);
  const Region* region(const std::string& name) const;
  const std::vector<Region>& regions() const { return regions_; }

  std::uint64_t structure_version() const { return structure_version_; }  // bumps on add/remove
  // How many entities moved in `frame` (by a device, a velocity or physics): counted as they
  // move, so asking costs nothing; 0 for a frame other than the last.
  size_t moved_in(std::uint64_t frame) const { return moved_frame_ == frame ? moved_count_ : 0; }

 protected:
  // What only the one who steps the world does (SteppedWorld: the emulator, the tests): not
  // reachable from a device, which gets a World&.
  // Physics: collision detection and `substeps` ODE steps; marks what moved with `frame`.
  void step(int substeps, std::uint64_t frame);
  // Contact begin/end since the last call, for pairs involving a sensor or an entity that asked
  // for contact events. Sorted, so delivery order does not depend on hashing.
  struct PairEvent {
    bool begin;
    EntityId a, b;
    std::string a_name, b_name;  // kept, since an end may outlive the entity (it was removed)
  };
  std::vector<PairEvent> take_pair_events();
  // While read-only (the devices' post_step: they read the settled world), whatever would change
  // the world throws std::logic_error naming `phase`, which faults the device that tried.
  void set_read_only(const char* phase) { read_only_ = phase; }
  // The world as it stands now becomes the one restore_initial() goes back to (the emulator
  // marks it once its devices are configured, before frame 1).
  void mark_initial();
  // Entities made since `first` (an id next_id() gave) join the marked state as they stand: a
  // device added to the running emulator is part of the plant a reset goes back to.
  void mark_initial_since(EntityId first);
  // The broad phase for the kinematic geoms there are now: after a batch of additions, once.
  void choose_broad_phase();
  EntityId next_id() const { return next_id_; }
  // Back to the marked state (the emulator's reset): what was made since is removed (its remove
  // listeners are told), what was removed since comes back under its own id, and every entity
  // has its marked pose, velocity and service state again; contacts start afresh (no end events)
  // and ODE's random state is the marked one. The physics of the frames that follow is the
  // physics that followed the mark: pairs of geoms meet in an order of their ids, never in the
  // order of the broad phase's lists, which depends on history.
  void restore_initial();

 private:
  struct Impl;
  void writable(const char* what) const;  // throws while read-only
  const char* read_only_ = nullptr;
  EntityId add_as(const EntitySpec& spec, EntityId id);          // add() under a given id
  Entity& enter(EntitySpec spec, EntityId parent, EntityId id);  // add(), its bookkeeping
  void update_subtree(Entity& e, bool self_moved);
  void create_physics(Entity& e);
  void place_in_physics(Entity& e);
  Entity& mut(EntityId id);
  std::string name_of(EntityId id) const;
  bool space_is_kinematic(const Entity& e) const;  // its geoms are in the kinematic space
  template <class F>
  void query_geoms(EntityId id, F&& pair) const;  // world.cpp: touching_now, deepest_overlap

  PhysicsSettings settings_;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<RayMirror> rays_;
  EntityTable entities_;
  std::unordered_map<std::string, EntityId> by_name_;
  std::set<EntityId> order_;  // ids grow, so this is creation order, for deterministic iteration
  std::vector<EntityId> moving_;
  std::vector<std::function<void(EntityId)>> remove_listeners_;
  mutable std::vector<EntityId> rays_stale_;  // told to the ray mirror on the next ray query
  void sync_rays() const;
  std::vector<Region> regions_;
  struct Marked {  // an entity as mark_initial() found it
    EntitySpec spec;
    Pose local;
    Vec3 lin, ang;
    bool active;
  };
  std::map<EntityId, Marked> initial_;
  static constexpr int kQuadtreeAbove = 2000;  // kinematic geoms: a quadtree beyond, a sweep below
  int quadtree_built_for_ = 0;                 // kinematic geoms when the quadtree was built (0: none)
  bool marked_ = false;
  EntityId next_id_ = 1;
  std::uint64_t frame_ = 0;
  std::uint64_t moved_frame_ = 0;  // the frame moved_count_ counts
  size_t moved_count_ = 0;
  void mark_moved(Entity& e, std::uint64_t frame) {
    if (e.moved_frame == frame) return;
    e.moved_frame = frame;
    if (frame != moved_frame_) moved_frame_ = frame, moved_count_ = 0;
    ++moved_count_;
  }
  std::uint64_t structure_version_ = 0;
};

// The world as the one who steps it holds it.
class SteppedWorld final : public World {
 public:
  using World::choose_broad_phase;
  using World::mark_initial;
  using World::mark_initial_since;
  using World::next_id;
  using World::PairEvent;
  using World::restore_initial;
  using World::set_read_only;
  using World::step;
  using World::take_pair_events;
  using World::World;
};

}  // namespace emu
