// Workpieces (the paper's sections 4.2.3 and 5.1.2): a workpiece is a *skin* (its identity and
// what rays and pictures see) that borrows a *body* (a dynamic compound of convex shapes) from a
// per-type pool while it moves. A body released in collision freezes at once onto what it
// touches; a body whose motion stays under a threshold for a while freezes onto its support. A
// frozen skin is a static child of its support, with the collision shapes, so it rides along,
// never creeps, costs nothing per frame, and other workpieces can land on it.
#pragma once
#include <algorithm>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "emulator/event_log.hpp"
#include "emulator/world.hpp"

namespace emu {

struct WorkpieceType {
  std::string name;
  std::vector<Shape> skin;  // visual geometry
  std::vector<Shape> body;  // collision compound (convex shapes)
  double mass = 0.2;
  Material material;
  std::string color = "orange";
  int pool = 4;  // bodies made at start; more are made on demand
  // false: never frozen for being still (parts that live in bulk and keep moving, such as the
  // O-rings on a vibrating feeder); still frozen when released in collision or onto a gripper.
  bool settle = true;
  // The radius of a sphere about the workpiece's origin that holds its body (what a producer's
  // outlet check keeps apart).
  double body_radius() const {
    double r = 0;
    for (const auto& s : body) r = std::max(r, s.bounding_radius());
    return r;
  }
};

struct WorkpieceSettings {
  double settle_speed = 0.02;  // m/s: below this (and settle_spin) a body counts as still
  double settle_spin = 0.3;    // rad/s
  double settle_time = 0.25;   // s of stillness before it freezes
  bool freeze = true;          // false: every workpiece stays dynamic (for comparison)
  int max_bodies = 2000;       // per type
};

class WorkpieceManager {
 public:
  enum class State { Waiting, Dynamic, Frozen };
  struct Workpiece {
    std::uint32_t id = 0;
    std::string type;
    State state = State::Waiting;
    EntityId skin = kNoEntity;
    EntityId body = kNoEntity;     // while dynamic
    EntityId support = kNoEntity;  // while frozen (kNoEntity: the world)
    double still_for = 0;
  };

  WorkpieceManager(World& world, EventLog& events, WorkpieceSettings settings = {});
  void add_type(const WorkpieceType& t);  // throws ConfigError on a duplicate
  const WorkpieceType* type(const std::string& name) const;
  std::vector<std::string> type_names() const;

  // A new workpiece enters at `pose`: the paper's figure 5, steps 2 to 11. Throws
  // std::invalid_argument for an unknown type or a non-finite pose. `by` names who made it.
  std::uint32_t create(const std::string& type, const Pose& pose, const std::string& by);
  void destroy(std::uint32_t id, const std::string& reason);
  // Freeze onto an entity (a gripper, a hook) at its current pose; unfreeze back to dynamics.
  void freeze(std::uint32_t id, EntityId onto);
  void unfreeze(std::uint32_t id);
  // After each physics step: settled bodies freeze; waiting skins get bodies.
  void update(double dt);

  // The pools as they stand become the ones reset() goes back to (marked with the world).
  void mark_initial();
  // Every workpiece is forgotten and the pools are the marked ones again (bodies made since
  // are left to the world's reset, which removes them with the skins), numbered from 1 again.
  // Returns how many workpieces there were. Call it before the world's restore_initial().
  size_t reset();

  const Workpiece* get(std::uint32_t id) const;
  std::uint32_t of_entity(EntityId e) const;  // the workpiece whose skin or body this is, or 0
  std::vector<std::uint32_t> ids() const;
  std::string skin_name(std::uint32_t id) const { return "workpiece_" + std::to_string(id); }
  size_t count(State s) const;
  size_t bodies(const std::string& type) const;  // made so far
  const WorkpieceSettings& settings() const { return settings_; }
  WorkpieceSettings& settings() { return settings_; }

 private:
  struct Pool {
    std::vector<EntityId> all, free;
  };
  void attach(Workpiece& w);              // steps 5 to 11
  void add_body(const WorkpieceType& t);  // one more body in the type's pool, parked
  void return_body(Workpiece& w);         // its body, if any, back to the pool
  void freeze_onto(Workpiece& w, EntityId onto, const char* why);
  EntityId make_skin(const Workpiece& w, const Pose& world_pose, EntityId parent, bool with_collision);
  EntityId support_of(const Workpiece& w) const;
  void on_remove(EntityId e);
  bool in_subtree(EntityId x, EntityId root) const;

  World& world_;
  EventLog& events_;
  WorkpieceSettings settings_;
  std::map<std::string, WorkpieceType> types_;
  std::map<std::string, Pool> pools_;
  std::map<std::string, Pool> initial_pools_;
  std::map<std::uint32_t, Workpiece> pieces_;
  std::map<EntityId, std::uint32_t> by_entity_;  // skins and active bodies
  std::set<std::uint32_t> active_;               // dynamic or waiting: what update() looks at
  void set_state(Workpiece& w, State s);
  std::uint32_t next_id_ = 1;
  bool removing_ = false;
  EntityId going_ = kNoEntity;  // an entity being removed: nothing freezes onto it
};

const char* workpiece_state_name(WorkpieceManager::State s);

}  // namespace emu
