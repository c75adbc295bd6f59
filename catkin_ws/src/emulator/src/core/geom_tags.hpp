#pragma once
// What the collision callbacks read about a geom (its data pointer), and where these are kept.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "emulator/entity.hpp"

namespace emu {

struct GeomTag {
  EntityId id;
  int index;  // of the geom among its entity's: with id, the order in which pairs meet
  unsigned long cat;
  double friction, restitution, rolling;
  const Entity* entity;          // stable: entities are held by unique_ptr
  const Vec3* surface_velocity;  // kinematic: the velocity its device gave it (else null)
  std::uint32_t group;           // its entity's collision group, interned (0: none)
};

// The tags side by side, in the order they were made, at addresses that never move. The narrow
// phase reads one side of each pair in key order, which is the order here, so those reads run
// through memory the way the prefetcher expects; each tag allocated on its own (between ODE's
// geoms) was a cache miss a touching pair at 400 rings on a vibrating plate. A freed slot is
// the next one reused.
class GeomTagPool {
 public:
  GeomTag* make(const GeomTag& t) {
    GeomTag* slot;
    if (!free_.empty()) {
      slot = free_.back();
      free_.pop_back();
    } else {
      if (blocks_.empty() || used_ == kBlock) {
        blocks_.push_back(std::make_unique<GeomTag[]>(kBlock));
        used_ = 0;
      }
      slot = &blocks_.back()[used_++];
    }
    *slot = t;
    return slot;
  }
  void release(GeomTag* t) { free_.push_back(t); }

 private:
  static constexpr std::size_t kBlock = 1024;
  std::vector<std::unique_ptr<GeomTag[]>> blocks_;
  std::size_t used_ = 0;
  std::vector<GeomTag*> free_;
};

}  // namespace emu
