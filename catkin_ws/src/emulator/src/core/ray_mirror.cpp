#include "ray_mirror.hpp"

#include <cmath>
#include <stdexcept>
#include <type_traits>

namespace emu {
namespace {

void set_transform(RTCGeometry g, const Pose& w) {
  const Eigen::Matrix3d r = w.q.toRotationMatrix();
  float m[12];
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) m[c * 3 + k] = static_cast<float>(r(k, c));
  for (int k = 0; k < 3; ++k) m[9 + k] = static_cast<float>(w.p[k]);
  rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m);
  rtcCommitGeometry(g);
}

void add_triangles(RTCDevice dev, RTCScene scene, const Shape& s) {
  std::vector<float> v;
  std::vector<unsigned> idx;
  tessellate(s, v, idx, 32);
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  float* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), v.size() / 3));
  std::copy(v.begin(), v.end(), vb);
  unsigned* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), idx.size() / 3));
  std::copy(idx.begin(), idx.end(), ib);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
}

void add_sphere(RTCDevice dev, RTCScene scene, const Shape& s) {
  // Exact spheres: Embree's point geometry, one point with its radius.
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
  float* p = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
  p[0] = float(s.offset.p.x());
  p[1] = float(s.offset.p.y());
  p[2] = float(s.offset.p.z());
  p[3] = float(s.radius);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
}

// The bytes that tell two lists of shapes apart (a mesh by its identity: a prototype keeps its
// shapes' meshes, so no other mesh takes their addresses while its key is in use).
std::string shape_key(const std::vector<Shape>& shapes) {
  std::string key;
  auto put = [&key](const auto& v) { key.append(reinterpret_cast<const char*>(&v), sizeof v); };
  for (const auto& s : shapes) {
    put(s.kind);
    put(s.size);
    put(s.radius);
    put(s.length);
    put(s.offset.p);
    put(s.offset.q.coeffs());
    const TriMesh* m = s.mesh.get();
    put(m);
  }
  return key;
}

// What Embree hands a filter: the ray's context, and what the filter needs to name the entity
// of a candidate hit. The context comes first, so that its address is this one's.
template <class EntityOf>
struct SkipContext {
  RTCIntersectContext ctx;
  const RaySkip* skip;
  const EntityOf* entity_of;

  // Called for every candidate hit, nearest or not: one the skip holds for is refused, and the
  // traversal goes on past it (casting again from beyond it took a whole traversal a skip).
  static void filter(const RTCFilterFunctionNArguments* a) {
    const auto* self = reinterpret_cast<const SkipContext*>(a->context);
    for (unsigned i = 0; i < a->N; ++i) {
      if (a->valid[i] != -1) continue;
      const unsigned inst = RTCHitN_instID(a->hit, a->N, i, 0);
      if ((*self->skip)((*self->entity_of)(inst).first)) a->valid[i] = 0;
    }
  }
};

// The first hit along a ray in `top`, passing over the entities `skip` holds for (if given).
// `entity_of(instance)` gives the entity and its world pose (for the normal) of a hit
// instance, or null.
template <class EntityOf>
std::optional<RayHit> intersect(RTCScene top, const Vec3& origin, const Vec3& dir_in, double max_distance,
                                const RaySkip* skip, const EntityOf& entity_of) {
  const double n = dir_in.norm();
  if (!(n > 0) || !origin.allFinite() || !dir_in.allFinite()) return std::nullopt;
  const Vec3 dir = dir_in / n;
  static_assert(std::is_standard_layout_v<SkipContext<EntityOf>>, "the filter finds the context at its address");
  SkipContext<EntityOf> sc{{}, skip, &entity_of};
  rtcInitIntersectContext(&sc.ctx);
  if (skip) sc.ctx.filter = &SkipContext<EntityOf>::filter;
  RTCRayHit rh;
  rh.ray.org_x = float(origin.x());
  rh.ray.org_y = float(origin.y());
  rh.ray.org_z = float(origin.z());
  rh.ray.dir_x = float(dir.x());
  rh.ray.dir_y = float(dir.y());
  rh.ray.dir_z = float(dir.z());
  rh.ray.tnear = 0;
  rh.ray.tfar = float(max_distance);
  rh.ray.mask = 0xffffffffu;
  rh.ray.flags = 0;
  rh.ray.time = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(top, &sc.ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const std::pair<EntityId, const Pose*> hit = entity_of(rh.hit.instID[0]);
  if (!hit.second) return std::nullopt;
  RayHit h;
  h.entity = hit.first;
  h.distance = rh.ray.tfar;
  h.point = origin + dir * h.distance;
  Vec3 ng(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);  // in the instance's frame
  ng = hit.second->q * ng;
  if (ng.norm() > 0) ng.normalize();
  if (ng.dot(dir) > 0) ng = -ng;  // facing the ray
  h.normal = ng;
  return h;
}

// Every scene the rays traverse takes the filter (the flag is per scene, instanced ones too).
const RTCSceneFlags kSceneFlags = RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;

// The frozen copy: instances of the mirror's prototypes at the poses of one moment.
class FrozenRays final : public RayView {
 public:
  explicit FrozenRays(RTCDevice device) : device_(device) {
    rtcRetainDevice(device_);
    top_ = rtcNewScene(device_);
    rtcSetSceneFlags(top_, kSceneFlags);
  }
  ~FrozenRays() override {
    rtcReleaseScene(top_);
    for (RTCScene p : protos_) rtcReleaseScene(p);
    rtcReleaseDevice(device_);
  }
  FrozenRays(const FrozenRays&) = delete;
  FrozenRays& operator=(const FrozenRays&) = delete;

  void add(EntityId id, RTCScene proto, const Pose& world) {
    rtcRetainScene(proto);
    protos_.push_back(proto);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, proto);
    set_transform(g, world);
    const unsigned gid = rtcAttachGeometry(top_, g);
    rtcReleaseGeometry(g);
    by_geom_[gid] = {id, world};
  }
  void commit() { rtcCommitScene(top_); }

  std::vector<std::optional<RayHit>> raycast_batch(const std::vector<Vec3>& origins, const std::vector<Vec3>& dirs,
                                                   double max_distance, const RaySkip* skip) const override {
    if (origins.size() != dirs.size())
      throw std::invalid_argument("raycast_batch: origins and directions differ in count");
    std::vector<std::optional<RayHit>> out(origins.size());
    auto entity_of = [this](unsigned inst) -> std::pair<EntityId, const Pose*> {
      auto f = by_geom_.find(inst);
      return f == by_geom_.end() ? std::pair<EntityId, const Pose*>{kNoEntity, nullptr}
                                 : std::pair<EntityId, const Pose*>{f->second.first, &f->second.second};
    };
    for (size_t i = 0; i < origins.size(); ++i)
      out[i] = intersect(top_, origins[i], dirs[i], max_distance, skip, entity_of);
    return out;
  }

 private:
  RTCDevice device_;
  RTCScene top_;
  std::vector<RTCScene> protos_;
  std::unordered_map<unsigned, std::pair<EntityId, Pose>> by_geom_;
};

}  // namespace

RayMirror::RayMirror() {
  device_ = rtcNewDevice("threads=1");  // the sim thread casts; no pool of workers to wake
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  top_ = rtcNewScene(device_);
  rtcSetSceneFlags(top_, kSceneFlags);
}

RayMirror::~RayMirror() {
  for (auto& [key, p] : protos_)
    if (p.scene) rtcReleaseScene(p.scene);
  rtcReleaseScene(top_);
  rtcReleaseDevice(device_);
}

void RayMirror::add(EntityId id, const std::vector<Shape>& shapes, const Pose& world) {
  if (shapes.empty()) return;
  std::string key = shape_key(shapes);
  Proto& p = protos_[key];
  if (p.users++ == 0) {
    p.key = std::move(key);
    p.shapes = shapes;
    for (const auto& s : shapes)
      if (s.mesh) p.meshes.push_back(s.mesh);
  }
  Item it;
  it.proto = &p;
  it.world = world;
  items_[id] = it;
  unplaced_.push_back(id);
}

void RayMirror::remove(EntityId id) {
  auto f = items_.find(id);
  if (f == items_.end()) return;
  Item& it = f->second;
  if (it.instance) {
    rtcDetachGeometry(top_, it.geom_id);
    by_geom_.erase(it.geom_id);
    top_dirty_ = true;
  }
  if (--it.proto->users == 0) {
    if (it.proto->scene) rtcReleaseScene(it.proto->scene);
    const std::string key = it.proto->key;  // not a reference into the node it erases
    protos_.erase(key);
  }
  items_.erase(f);
}

void RayMirror::move(EntityId id, const Pose& world) {
  auto f = items_.find(id);
  if (f == items_.end()) return;
  f->second.world = world;
  if (!f->second.instance) return;  // placed where it is when commit makes it
  if (!f->second.dirty) dirty_.push_back(id);
  f->second.dirty = true;
}

void RayMirror::build(Proto& p) {
  p.scene = rtcNewScene(device_);
  // Robust: a ray through the shared edge of two triangles must not slip between them.
  rtcSetSceneFlags(p.scene, kSceneFlags);
  for (const auto& s : p.shapes) {
    if (s.kind == Shape::Kind::Sphere)
      add_sphere(device_, p.scene, s);
    else
      add_triangles(device_, p.scene, s);
  }
  rtcCommitScene(p.scene);
  p.shapes.clear();  // the scene has their triangles; `meshes` keeps the key's addresses taken
  p.shapes.shrink_to_fit();
}

void RayMirror::commit() {
  for (EntityId id : unplaced_) {
    auto f = items_.find(id);
    if (f == items_.end() || f->second.instance) continue;  // removed since, or placed
    Item& it = f->second;
    if (!it.proto->scene) build(*it.proto);
    it.instance = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(it.instance, it.proto->scene);
    set_transform(it.instance, it.world);
    it.geom_id = rtcAttachGeometry(top_, it.instance);
    rtcReleaseGeometry(it.instance);  // the scene holds it
    by_geom_[it.geom_id] = id;
    top_dirty_ = true;
  }
  unplaced_.clear();
  for (EntityId id : dirty_) {
    auto f = items_.find(id);
    if (f == items_.end() || !f->second.dirty) continue;
    set_transform(f->second.instance, f->second.world);
    f->second.dirty = false;
    top_dirty_ = true;
  }
  dirty_.clear();
  if (top_dirty_) rtcCommitScene(top_);
  top_dirty_ = false;
}

std::optional<RayHit> RayMirror::cast(const Vec3& origin, const Vec3& dir, double max_distance, const RaySkip* skip) {
  commit();
  auto entity_of = [this](unsigned inst) -> std::pair<EntityId, const Pose*> {
    auto f = by_geom_.find(inst);
    if (f == by_geom_.end()) return {kNoEntity, nullptr};
    return {f->second, &items_.at(f->second).world};
  };
  return intersect(top_, origin, dir, max_distance, skip, entity_of);
}

std::shared_ptr<const RayView> RayMirror::freeze() {
  commit();  // every prototype built
  auto frozen = std::make_shared<FrozenRays>(device_);
  for (const auto& [id, it] : items_) frozen->add(id, it.proto->scene, it.world);
  frozen->commit();
  return frozen;
}

}  // namespace emu
