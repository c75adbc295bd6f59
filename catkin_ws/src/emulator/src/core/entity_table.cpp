#include "emulator/entity_table.hpp"

#include <algorithm>
#include <utility>

namespace emu {

void EntityTable::insert(std::unique_ptr<Entity> e) {
  const EntityId id = e->id;
  if (id == kNoEntity) throw std::invalid_argument("entity table: id 0 is no entity's");
  if (contains(id)) throw std::invalid_argument("entity table: id " + std::to_string(id) + " is taken");
  if (2 * (size_ + 1) > slots_.size()) {
    std::vector<Slot> old(std::max<size_t>(64, 2 * slots_.size()));
    old.swap(slots_);
    for (Slot& s : old)
      if (s.id != kNoEntity) {
        size_t i = home(s.id);
        while (slots_[i].id != kNoEntity) i = next(i);
        slots_[i] = std::move(s);
      }
  }
  size_t i = home(id);
  while (slots_[i].id != kNoEntity) i = next(i);
  slots_[i].id = id;
  slots_[i].entity = std::move(e);
  ++size_;
}

bool EntityTable::erase(EntityId id) {
  if (slots_.empty() || id == kNoEntity) return false;
  size_t hole = home(id);
  while (slots_[hole].id != id) {
    if (slots_[hole].id == kNoEntity) return false;
    hole = next(hole);
  }
  slots_[hole].entity.reset();
  slots_[hole].id = kNoEntity;
  --size_;
  // Backward shift: each entry after the hole that may not stay behind it (its home is not in
  // (hole, j]) moves into the hole, so that no probe ever meets a gap before its entry.
  for (size_t j = next(hole); slots_[j].id != kNoEntity; j = next(j)) {
    const size_t h = home(slots_[j].id);
    const bool stays = hole < j ? (h > hole && h <= j) : (h > hole || h <= j);
    if (stays) continue;
    slots_[hole] = std::move(slots_[j]);
    slots_[j].id = kNoEntity;
    hole = j;
  }
  return true;
}

}  // namespace emu
