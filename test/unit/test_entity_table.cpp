// The world's table of entities by id against std::map, over seeded random runs of inserts,
// erases and lookups: ids in order (as the world hands them out), scattered, and ids that all
// land on the same few slots (multiples of the table's size), which make the longest probes
// and the erases that must shift their neighbours back.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "emulator/entity_table.hpp"

using namespace emu;

namespace {

std::unique_ptr<Entity> entity(EntityId id) {
  auto e = std::make_unique<Entity>();
  e->id = id;
  e->spec.name = "e" + std::to_string(id);
  return e;
}

}  // namespace

TEST(EntityTable, PropertyItHoldsWhatAMapHolds) {
  for (unsigned seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    const int pattern = seed % 3;  // 0: in order, 1: scattered, 2: crowding a few slots
    EntityId next = 1;
    auto new_id = [&]() -> EntityId {
      if (pattern == 0) return next++;
      if (pattern == 1) return 1 + EntityId(rng() % 100000);
      return EntityId(64 * (1 + rng() % 40) + rng() % 3);
    };
    EntityTable table;
    std::map<EntityId, std::string> model;
    const int ops = 200 + int(u(rng) * 3000);
    for (int k = 0; k < ops; ++k) {
      const double r = u(rng);
      if (r < 0.55) {
        const EntityId id = new_id();
        if (model.count(id)) {
          EXPECT_THROW(table.insert(entity(id)), std::invalid_argument);
          continue;
        }
        table.insert(entity(id));
        model[id] = "e" + std::to_string(id);
      } else if (r < 0.85 && !model.empty()) {
        auto it = model.begin();
        std::advance(it, rng() % model.size());
        ASSERT_TRUE(table.erase(it->first));
        model.erase(it);
      } else {
        const EntityId id = new_id();
        EXPECT_EQ(table.erase(id), model.erase(id) == 1);
      }
      ASSERT_EQ(table.size(), model.size());
    }
    for (const auto& [id, name] : model) {
      const Entity* e = table.find(id);
      ASSERT_NE(e, nullptr) << "id " << id;
      EXPECT_EQ(e->id, id);
      EXPECT_EQ(e->name(), name);
    }
    for (int k = 0; k < 500; ++k) {
      const EntityId id = new_id();
      EXPECT_EQ(table.contains(id), model.count(id) == 1) << "id " << id;
    }
  }
}

TEST(EntityTable, NoEntityIsNeverAnId) {
  EntityTable table;
  EXPECT_EQ(table.find(kNoEntity), nullptr);
  EXPECT_THROW(table.insert(entity(kNoEntity)), std::invalid_argument);
  EXPECT_THROW(table.at(7), std::out_of_range);
  table.insert(entity(7));
  EXPECT_EQ(table.at(7).id, 7u);
  EXPECT_FALSE(table.erase(kNoEntity));
}
