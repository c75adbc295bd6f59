// The Embree mirror of the world's geometry: one instanced prototype per distinct list of
// shapes (every workpiece of a type, every AGV of a fleet shares one), so moving an entity only
// changes a transform. Nothing is built as entities are added: the first ray cast, freeze or
// commit (the world's mark_initial, at the end of a scene's load) builds the prototypes not yet
// built, the instances not yet made and the top-level BVH. A prototype each, built as the
// entity was added, put 216 KB between one O-ring's ODE geoms and the next's: the physics step
// of 800 rings paid for it in cache and TLB misses.
#pragma once
#include <memory>
#include <optional>
#include <string>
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
  std::shared_ptr<const RayView> freeze();
  // Builds now what the next cast would: a scene's start pays for its prototypes, not its
  // first frame that looks (a realtime frame has 10 ms).
  void commit();

 private:
  struct Proto {
    std::string key;                               // of its shapes (shape_key)
    std::vector<Shape> shapes;                     // until built
    std::vector<std::shared_ptr<TriMesh>> meshes;  // while the key (their addresses) is in use
    RTCScene scene = nullptr;
    int users = 0;
  };
  struct Item {
    Proto* proto = nullptr;          // in protos_ (whose nodes do not move)
    RTCGeometry instance = nullptr;  // made by commit
    unsigned geom_id = RTC_INVALID_GEOMETRY_ID;
    Pose world;
    bool dirty = false;
  };
  void build(Proto& p);
  RTCDevice device_ = nullptr;
  RTCScene top_ = nullptr;
  std::unordered_map<std::string, Proto> protos_;
  std::unordered_map<EntityId, Item> items_;
  std::unordered_map<unsigned, EntityId> by_geom_;
  std::vector<EntityId> unplaced_;  // added, without an instance yet
  std::vector<EntityId> dirty_;
  bool top_dirty_ = true;
};

}  // namespace emu
