// The Embree mirror of the world's geometry: one instanced prototype per entity, so moving an
// entity only changes a transform. The top-level BVH is rebuilt lazily, on the first ray cast
// after something moved: a world nobody looks at pays nothing.
#pragma once
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include <embree3/rtcore.h>

#include "emulator/entity.hpp"
#include "emulator/ray_view.hpp"

namespace emu {

class RayMirror {
 public:
  RayMirror();
  ~RayMirror();
  void add(EntityId id, const std::vector<Shape>& shapes, const Pose& world);
  void remove(EntityId id);
  void move(EntityId id, const Pose& world);
  std::optional<RayHit> cast(const Vec3& origin, const Vec3& dir, double max_distance, const RaySkip* skip);
  // A top-level scene of its own over the same prototypes, at the poses of now: safe to cast
  // against from another thread while this mirror moves on (the prototypes are never changed
  // after they are built, and the copy keeps those of removed entities alive).
  std::shared_ptr<const RayView> freeze() const;

 private:
  struct Item {
    RTCScene proto = nullptr;
    RTCGeometry instance = nullptr;
    unsigned geom_id = RTC_INVALID_GEOMETRY_ID;
    Pose world;
    bool dirty = false;
  };
  void commit();
  RTCDevice device_ = nullptr;
  RTCScene top_ = nullptr;
  std::unordered_map<EntityId, Item> items_;
  std::unordered_map<unsigned, EntityId> by_geom_;
  std::vector<EntityId> dirty_;
  bool top_dirty_ = true;
};

}  // namespace emu
