#pragma once
// Where ODE's objects live: pools of their own (src/core/ode_memory.cpp says why).
#include <cstddef>

namespace emu {

// Gives ODE's allocations pools of their own; called once, before ODE allocates anything
// (ode_init_once, in world.cpp).
void install_ode_memory();

// What the pools hold: for the tests.
struct OdeMemoryStats {
  std::size_t chunks = 0;       // of the pools' own memory, kChunk bytes each
  std::size_t live_blocks = 0;  // allocated and not freed, pooled or not
};
OdeMemoryStats ode_memory_stats();

}  // namespace emu
