// ODE's small objects (bodies, geoms, their poses, joints) in pools of their own, packed in the
// order they are made. From the heap they would sit between whatever the emulator allocates
// while it adds an entity (its spec, names, device state, ...): O-rings' bodies were 8.6 KB
// apart instead of plain ODE's 4.7, and a fleet's geoms spread alike, so the broad phase and
// the solver walked more cache lines and pages a step (the feeder's step at 400 rings 5 %
// slower than plain ODE's; 10,000 wandering AGVs 7.8 against 6.7 ms a frame, one run each).
//
// Every block carries its size class in a header of its own, so a free never trusts the size
// ODE passes. Freed blocks go back to their class's list; the chunks are never given back (a
// world that had 10,000 AGVs keeps their memory for the next ones).
#include "emulator/ode_memory.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <vector>

namespace emu {
namespace {

constexpr std::size_t kHeader = 16;      // keeps what ODE gets 16-byte aligned, as malloc's
constexpr std::size_t kStep = 16;        // size classes: 16, 32, ... kLargest bytes with the header
constexpr std::size_t kLargest = 1024;   // larger blocks come from malloc (with the header too)
constexpr std::size_t kChunk = 1 << 20;  // the pools' memory, taken a megabyte at a time
constexpr std::uint32_t kMagic = 0x0de9001u;

struct Header {
  std::uint32_t magic;
  std::uint32_t size_class;  // 0: from malloc
  std::uint64_t bytes;       // what was asked for
};
static_assert(sizeof(Header) == kHeader, "the header keeps the block aligned");

struct Pools {
  std::mutex lock;  // worlds may be made in more than one thread
  void* free_list[kLargest / kStep + 1] = {};
  std::vector<char*> chunks;
  char* next = nullptr;
  std::size_t left = 0;
  std::size_t live = 0;
};

Pools& pools() {
  static Pools* p = new Pools;  // never destroyed: ODE may free after static destructors ran
  return *p;
}

std::size_t class_of(std::size_t bytes) { return (bytes + kHeader + kStep - 1) / kStep; }

void* ode_alloc(dsizeint n) {
  Pools& p = pools();
  const std::size_t c = class_of(n);
  void* block = nullptr;
  if (c * kStep > kLargest) {
    block = std::malloc(n + kHeader);
    if (!block) throw std::bad_alloc();
    *static_cast<Header*>(block) = {kMagic, 0, n};
    std::lock_guard<std::mutex> l(p.lock);
    ++p.live;
  } else {
    std::lock_guard<std::mutex> l(p.lock);
    if (void* f = p.free_list[c]) {
      p.free_list[c] = *static_cast<void**>(f);
      block = f;
    } else {
      if (p.left < c * kStep) {
        auto* chunk = static_cast<char*>(std::aligned_alloc(64, kChunk));
        if (!chunk) throw std::bad_alloc();  // the pool as it was: its tail too small, not null
        p.chunks.push_back(chunk);
        p.next = chunk;
        p.left = kChunk;
      }
      block = p.next;
      p.next += c * kStep;
      p.left -= c * kStep;
    }
    ++p.live;
    *static_cast<Header*>(block) = {kMagic, std::uint32_t(c), n};
  }
  return static_cast<char*>(block) + kHeader;
}

// The block's header, or null for memory that is not a live block of ours: allocated before the
// pools were installed, or a pooled block freed a second time before it was handed out again
// (its header then holds the free list's link). Left alone, with a word on stderr, since
// neither free() nor a pool could take it. A second free after the block was reused, or of a
// block from malloc, is beyond what a header can tell.
Header* header_of(void* ptr) {
  auto* h = reinterpret_cast<Header*>(static_cast<char*>(ptr) - kHeader);
  if (h->magic == kMagic) return h;
  static std::once_flag said;
  std::call_once(said, [] {
    std::fprintf(stderr, "[emulator] ODE freed memory that is not a live block of its pools: left as it is\n");
  });
  return nullptr;
}

void ode_free(void* ptr, dsizeint) {
  if (!ptr) return;
  Header* h = header_of(ptr);
  if (!h) return;
  Pools& p = pools();
  const std::uint32_t c = h->size_class;
  h->magic = 0;  // a second free of the same block is caught above
  if (c == 0) {
    std::free(h);
    std::lock_guard<std::mutex> l(p.lock);
    --p.live;
    return;
  }
  std::lock_guard<std::mutex> l(p.lock);
  *reinterpret_cast<void**>(h) = p.free_list[c];
  p.free_list[c] = h;
  --p.live;
}

void* ode_realloc(void* ptr, dsizeint old_size, dsizeint n) {
  if (!ptr) return ode_alloc(n);
  Header* h = header_of(ptr);
  if (!h) {  // not ours: ODE's size is all there is to go by (the old block is left alone)
    void* moved = ode_alloc(n);
    std::memcpy(moved, ptr, std::min<std::size_t>(old_size, n));
    return moved;
  }
  if (h->size_class && n + kHeader <= h->size_class * kStep) {  // still fits its block
    h->bytes = n;
    return ptr;
  }
  void* grown = ode_alloc(n);
  std::memcpy(grown, ptr, std::min<std::size_t>(h->bytes, n));
  ode_free(ptr, 0);
  return grown;
}

}  // namespace

void install_ode_memory() {
  dSetAllocHandler(&ode_alloc);
  dSetReallocHandler(&ode_realloc);
  dSetFreeHandler(&ode_free);
}

OdeMemoryStats ode_memory_stats() {
  Pools& p = pools();
  std::lock_guard<std::mutex> l(p.lock);
  return {p.chunks.size(), p.live};
}

}  // namespace emu
