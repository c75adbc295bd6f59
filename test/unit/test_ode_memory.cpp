// ODE's allocations in the emulator's pools (src/core/ode_memory.cpp): blocks never overlap,
// keep what was written in them through reallocations, and are reused once freed.
#include <gtest/gtest.h>

#include <ode/ode.h>

#include <cstring>
#include <random>
#include <vector>

#include "emulator/ode_memory.hpp"
#include "emulator/world.hpp"

using namespace emu;

namespace {

struct Block {
  unsigned char* p;
  std::size_t n;
  unsigned char fill;
};

bool intact(const Block& b) {
  for (std::size_t i = 0; i < b.n; ++i)
    if (b.p[i] != static_cast<unsigned char>(b.fill + i)) return false;
  return true;
}

void paint(Block& b) {
  for (std::size_t i = 0; i < b.n; ++i) b.p[i] = static_cast<unsigned char>(b.fill + i);
}

}  // namespace

TEST(OdeMemory, PropertyBlocksNeverOverlapAndKeepTheirBytes) {
  SteppedWorld installs;  // the first world installs the pools
  for (unsigned seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> op(0, 9), small(1, 1100), big(1101, 20000);
    std::vector<Block> live;
    for (int k = 0; k < 3000; ++k) {
      const int o = op(rng);
      if (o < 5 || live.empty()) {  // allocate: mostly pooled sizes, some from malloc
        Block b;
        b.n = std::size_t(o == 0 ? big(rng) : small(rng));
        b.p = static_cast<unsigned char*>(dAlloc(b.n));
        ASSERT_EQ(reinterpret_cast<std::uintptr_t>(b.p) % 16, 0u) << "aligned as malloc's";
        b.fill = static_cast<unsigned char>(rng());
        paint(b);
        live.push_back(b);
      } else if (o < 8) {  // free one, checking it first
        const std::size_t i = rng() % live.size();
        ASSERT_TRUE(intact(live[i])) << "block " << i << " of " << live[i].n << " bytes was overwritten";
        dFree(live[i].p, live[i].n);
        live.erase(live.begin() + long(i));
      } else {  // grow or shrink one: what it held survives up to the smaller size
        const std::size_t i = rng() % live.size();
        Block& b = live[i];
        ASSERT_TRUE(intact(b));
        const std::size_t n = std::size_t(o == 9 ? big(rng) : small(rng));
        b.p = static_cast<unsigned char*>(dRealloc(b.p, b.n, n));
        const std::size_t kept = std::min(b.n, n);
        for (std::size_t j = 0; j < kept; ++j)
          ASSERT_EQ(b.p[j], static_cast<unsigned char>(b.fill + j)) << "byte " << j << " lost in a reallocation";
        b.n = n;
        paint(b);
      }
    }
    for (const Block& b : live) {
      ASSERT_TRUE(intact(b));
      dFree(b.p, b.n);
    }
  }
}

TEST(OdeMemory, TheMemoryOfRemovedBodiesIsReused) {
  SteppedWorld w;
  auto cycle = [&w](int round) {
    std::vector<EntityId> made;
    for (int i = 0; i < 2000; ++i) {
      EntitySpec e;
      e.name = "crate_" + std::to_string(round) + "_" + std::to_string(i);
      e.body = BodyType::Dynamic;
      e.shapes.push_back(Shape::box(Vec3(0.1, 0.1, 0.1)));
      e.pose = Pose(Vec3(0.3 * (i % 50), 0.3 * (i / 50), 0.2), Quat::Identity());
      made.push_back(w.add(e));
    }
    for (EntityId id : made) w.remove(id);
  };
  cycle(0);  // the spaces' own arrays grow to what 2,000 bodies need, and stay so
  const std::size_t chunks = ode_memory_stats().chunks, blocks = ode_memory_stats().live_blocks;
  for (int round = 1; round <= 5; ++round) cycle(round);
  EXPECT_EQ(ode_memory_stats().chunks, chunks) << "five more rounds of 2,000 bodies took new memory";
  EXPECT_EQ(ode_memory_stats().live_blocks, blocks) << "blocks left behind by removed bodies";
}

TEST(OdeMemory, ABlockFreedTwiceIsLeftAloneAndTheNextOnesDoNotOverlap) {
  SteppedWorld installs;
  void* a = dAlloc(100);
  dFree(a, 100);
  dFree(a, 100);  // said on stderr, and ignored: the free list holds it once
  void* b = dAlloc(100);
  void* c = dAlloc(100);
  EXPECT_NE(b, c);
  dFree(b, 100);
  dFree(c, 100);
}
