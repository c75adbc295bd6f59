// What rays can be cast against: the world itself (on the sim thread), or a frozen copy of its
// geometry (World::freeze_rays) that another thread may cast against while the world moves on:
// a picture rendered off the sim thread shows one frame, however long it takes.
#pragma once
#include <functional>
#include <optional>
#include <vector>

#include "emulator/entity.hpp"

namespace emu {

// Entities a ray passes through, as if they were not there (a scanner's own vehicle). Called
// from inside the ray tracer's traversal: it must not throw.
using RaySkip = std::function<bool(EntityId)>;

class RayView {
 public:
  virtual ~RayView() = default;
  // One hit (or none) per ray, against every non-sensor entity with shapes. Directions need
  // not be normalized. Hits on entities `skip` holds for are passed over in the same traversal
  // (asked only of the entities the rays meet).
  virtual std::vector<std::optional<RayHit>> raycast_batch(const std::vector<Vec3>& origins,
                                                           const std::vector<Vec3>& directions, double max_distance,
                                                           const RaySkip* skip = nullptr) const = 0;
};

}  // namespace emu
