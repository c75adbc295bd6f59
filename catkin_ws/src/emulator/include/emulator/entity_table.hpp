// The world's entities by id. Moving an entity looks it up (a hundred arms: 700 links every
// frame), and a node-based hash map paid a division and a cache miss or three for each. Ids
// are handed out in order, so their low bits alone place them: a robot's links sit side by
// side in one flat array, open-addressed with linear probing.
#pragma once
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "emulator/entity.hpp"

namespace emu {

class EntityTable {
 public:
  Entity* find(EntityId id) const {
    if (slots_.empty() || id == kNoEntity) return nullptr;
    for (size_t i = home(id);; i = next(i)) {
      const Slot& s = slots_[i];
      if (s.id == id) return s.entity.get();
      if (s.id == kNoEntity) return nullptr;
    }
  }
  Entity& at(EntityId id) const {
    Entity* e = find(id);
    if (!e) throw std::out_of_range("no entity with id " + std::to_string(id));
    return *e;
  }
  bool contains(EntityId id) const { return find(id) != nullptr; }
  size_t size() const { return size_; }
  // Takes `e` under its id, which must be new and not kNoEntity.
  void insert(std::unique_ptr<Entity> e);
  // Its entity is destroyed; false if there was none.
  bool erase(EntityId id);

 private:
  struct Slot {
    EntityId id = kNoEntity;  // kNoEntity: empty
    std::unique_ptr<Entity> entity;
  };
  std::vector<Slot> slots_;  // a power of two long, at most half full
  size_t size_ = 0;
  size_t home(EntityId id) const { return id & (slots_.size() - 1); }
  size_t next(size_t i) const { return (i + 1) & (slots_.size() - 1); }
};

}  // namespace emu
