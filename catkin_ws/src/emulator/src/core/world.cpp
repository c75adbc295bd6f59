#include "number_text.hpp"
#include "emulator/world.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <unordered_set>

#include "geom_tags.hpp"
#include "emulator/ode_memory.hpp"
#include "ray_mirror.hpp"

namespace emu {

const char* body_type_name(BodyType t) {
  switch (t) {
    case BodyType::Static:
      return "static";
    case BodyType::Kinematic:
      return "kinematic";
    case BodyType::Dynamic:
      return "dynamic";
  }
  return "?";
}

bool parse_body_type(const std::string& s, BodyType& out) {
  if (s == "static")
    out = BodyType::Static;
  else if (s == "kinematic")
    out = BodyType::Kinematic;
  else if (s == "dynamic")
    out = BodyType::Dynamic;
  else
    return false;
  return true;
}

bool Region::contains(const Vec3& w) const {
  Vec3 l = pose.inverse() * w;
  return (l.cwiseAbs().array() <= (size / 2).array()).all();
}

namespace {

// Collision categories. ODE tests a pair when either side's collide bits match the other's
// category, so static-static, kinematic-static and sensor-sensor pairs are never even tested.
enum : unsigned long {
  kCatStatic = 1,
  kCatDynamic = 2,
  kCatKinematic = 4,
  kCatSensor = 8,
  kCatListen = 16,
  kCatAll = 31,
  kCatGrouped = 32,  // not a category: the geom's entity has a collision group (no collide bits hold it)
};

// A geom's category bits carry, above its categories, its key: (entity id, geom index), the
// order in which its pairs meet. ODE tests categories only against the other geom's collide
// bits, which never reach above kCatAll, so the key changes no test; the broad phase's callback
// reads it from the geom ODE has just read, where the tag is memory of its own: reading the
// tags there was a cache miss a pair, 13 % of a step of 400 rings on a vibrating plate. Keys
// are unique, so the bits order pairs as the keys do.
constexpr int kKeyShift = 8, kIndexBits = 20;  // ids are 32 bits: 8 + 20 + 32 = 60 of 64
static_assert(sizeof(unsigned long) == 8, "a geom's key needs 64-bit category bits");
static_assert((std::size_t(1) << kIndexBits) > std::size_t(SceneLimits::max_shapes), "a geom index needs its bits");

unsigned long category_bits(const GeomTag& t) {
  const unsigned long key = (static_cast<unsigned long>(t.id) << kIndexBits) | static_cast<unsigned long>(t.index);
  return (key << kKeyShift) | t.cat | (t.group ? static_cast<unsigned long>(kCatGrouped) : 0ul);
}

EntityId entity_of_bits(unsigned long bits) { return EntityId(bits >> (kKeyShift + kIndexBits)); }

const GeomTag& tag_of(dGeomID g) { return *static_cast<const GeomTag*>(dGeomGetData(g)); }

std::uint64_t pair_key(EntityId a, EntityId b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(a) << 32) | b;
}

// ODE's own checks (a body's mass, a quaternion it cannot normalize, ...) end in abort() unless
// a handler leaves by other means: here they throw, so the caller can refuse or fault.
[[noreturn]] void ode_error(int num, const char* msg, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, msg, ap);
  throw PhysicsError("ODE error " + std::to_string(num) + ": " + buf);
}

void ode_message(int num, const char* msg, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, msg, ap);
  std::fprintf(stderr, "[emulator] ODE message %d: %s\n", num, buf);
}

void ode_init_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    install_ode_memory();
    dInitODE2(0);
    dSetErrorHandler(&ode_error);
    dSetDebugHandler(&ode_error);
    dSetMessageHandler(&ode_message);
  });
}

std::string check_size(double v, const char* what) {
  if (!(v >= SceneLimits::min_size && v <= SceneLimits::max_size))
    return std::string(what) + " must be in [" + num(SceneLimits::min_size) + ", " + num(SceneLimits::max_size) +
           "] m, not " + num(v);
  return "";
}

std::string check_shape(const Shape& s) {
  if (!s.offset.finite() || s.offset.p.cwiseAbs().maxCoeff() > SceneLimits::coordinate)
    return "a shape's offset is not finite or too far";
  switch (s.kind) {
    case Shape::Kind::Box:
      for (int i = 0; i < 3; ++i)
        if (auto bad = check_size(s.size[i], "a box side"); !bad.empty()) return bad;
      return "";
    case Shape::Kind::Sphere:
      return check_size(s.radius, "a sphere's radius");
    case Shape::Kind::Cylinder:
    case Shape::Kind::Capsule:
      if (auto bad = check_size(s.radius, "a radius"); !bad.empty()) return bad;
      if (s.kind == Shape::Kind::Capsule && s.length == 0) return "";  // a capsule without a middle: a sphere
      return check_size(s.length, "a length");
    case Shape::Kind::Mesh: {
      if (!s.mesh || s.mesh->triangle_count() == 0) return "a mesh shape without triangles";
      Vec3 lo, hi;
      s.mesh->bounds(lo, hi);
      if (!lo.allFinite() || !hi.allFinite() || (hi - lo).maxCoeff() > SceneLimits::max_size)
        return "a mesh larger than " + num(SceneLimits::max_size) + " m";
      return "";
    }
  }
  return "";
}

void to_ode(const Quat& q, dQuaternion out) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

// A geom without a body, where its entity and offset put it.
void place_geom(dGeomID g, const Pose& w) {
  dGeomSetPosition(g, w.p.x(), w.p.y(), w.p.z());
  dQuaternion q;
  to_ode(w.q, q);
  dGeomSetQuaternion(g, q);
}

}  // namespace

std::string check_entity_spec(const EntitySpec& spec) {
  if (spec.name.empty()) return "an entity needs a name";
  if (!spec.pose.finite()) return "pose is not finite";
  if (spec.pose.p.cwiseAbs().maxCoeff() > SceneLimits::coordinate)
    return "position " + num(spec.pose.p.cwiseAbs().maxCoeff()) + " m from the origin is beyond the " +
           num(SceneLimits::coordinate) + " m a scene may span";
  const double qn = spec.pose.q.norm();
  if (!std::isfinite(qn) || qn < 1e-9) return "orientation cannot be normalized (quaternion norm " + num(qn) + ")";
  if (spec.sensor && spec.body == BodyType::Dynamic) return "a sensor cannot be dynamic";
  if (spec.body == BodyType::Dynamic && spec.shapes.empty()) return "a dynamic body needs shapes";
  if (spec.shapes.size() > std::size_t(SceneLimits::max_shapes))
    return std::to_string(spec.shapes.size()) + " shapes, more than the " + std::to_string(SceneLimits::max_shapes) +
           " an entity may have";
  if (spec.body == BodyType::Dynamic && !(spec.mass >= SceneLimits::min_mass && spec.mass <= SceneLimits::max_mass))
    return "mass must be in [" + num(SceneLimits::min_mass) + ", " + num(SceneLimits::max_mass) + "] kg, not " +
           num(spec.mass);
  const Material& m = spec.material;
  if (!(m.friction >= 0 && m.friction <= SceneLimits::max_friction) || !(m.restitution >= 0 && m.restitution <= 1) ||
      !(m.rolling_friction >= 0 && m.rolling_friction <= SceneLimits::max_rolling_friction))
    return "friction must be in [0, " + num(SceneLimits::max_friction) +
           "], restitution in [0, 1], rolling_friction in [0, " + num(SceneLimits::max_rolling_friction) + "]";
  for (const auto* list : {&spec.shapes, &spec.visual})
    for (const auto& s : *list)
      if (auto bad = check_shape(s); !bad.empty()) return bad;
  return "";
}

struct World::Impl {
  dWorldID world = nullptr;
  // Three broad-phase spaces, so that each pair of kinds is tested only as often as it matters:
  // dynamic bodies against everything every substep; kinematic entities and sensors among
  // themselves once per frame; static geometry never against itself or against kinematics.
  dSpaceID dynamic = nullptr;    // dynamic bodies
  dSpaceID kinematic = nullptr;  // kinematic entities, sensors, and what rides on them
  dSpaceID statics = nullptr;    // never-moving geometry, in a quadtree that is not rebuilt per step
  dJointGroupID contacts = nullptr;
  int max_contacts = 8;

  struct Physics {
    dBodyID body = nullptr;
    std::vector<dGeomID> geoms;
    std::vector<GeomTag*> tags;  // in tag_pool
    // The only geom's offset, for an entity of one shape: a kinematic one (an AGV, a trolley) is
    // placed every frame it moves, and at 10,000 of them each read beyond this node (the geoms'
    // list, the spec's shapes) was a cache miss.
    dGeomID only_geom = nullptr;
    Pose only_offset;
    Vec3 com = Vec3::Zero();  // body origin in the entity frame (dynamic: centre of mass)
    // Kinematic entities have no ODE body: ODE would integrate thousands of them every substep
    // for nothing. A velocity given by its device moves it (integrated here, once per frame) and
    // drags what rests on it through the contact's surface motion.
    Vec3 lin = Vec3::Zero(), ang = Vec3::Zero();
    bool velocity_driven = false;
  };
  std::unordered_map<EntityId, Physics> phys;
  GeomTagPool tag_pool;
  std::unordered_map<std::string, std::uint32_t> groups;  // collision groups, interned from 1
  std::uint32_t group_of(const std::string& name) {
    if (name.empty()) return 0;
    return groups.try_emplace(name, std::uint32_t(groups.size() + 1)).first->second;
  }
  // A collision group's kinematic geoms (a robot's links) are one simple space inside the
  // kinematic space: the broad phase sees a hundred arms as a hundred boxes, never pairs a
  // link with its neighbour (which overlap at every joint), and a group that listens for
  // contacts meets the statics in one query. Nothing ever collides the space with itself.
  // Its sublevel is below the world's spaces' (kSpaceLevel), so that dSpaceCollide2 with the
  // statics walks the quadtree once with the group's box instead of once for each link.
  std::map<std::uint32_t, dSpaceID> group_spaces;
  static constexpr int kSpaceLevel = 1;
  dSpaceID kinematic_space_of(std::uint32_t group) {
    if (!group) return kinematic;
    dSpaceID& s = group_spaces[group];
    if (!s) {
      s = dSimpleSpaceCreate(kinematic);
      dSpaceSetSublevel(s, kSpaceLevel - 1);
    }
    return s;
  }
  // A group space left empty (its robot removed) leaves the broad phase.
  void drop_if_empty(dSpaceID s) {
    if (s == kinematic || s == dynamic || s == statics || dSpaceGetNumGeoms(s) > 0) return;
    for (auto it = group_spaces.begin(); it != group_spaces.end(); ++it)
      if (it->second == s) {
        group_spaces.erase(it);
        dSpaceDestroy(s);
        listener_queries_stale = true;
        return;
      }
  }
  std::unordered_map<const TriMesh*, dTriMeshDataID> mesh_data;
  std::vector<std::shared_ptr<TriMesh>> meshes_kept;
  std::vector<EntityId> dynamic_ids;  // sorted by id, for a deterministic sync order
  std::set<EntityId> driven;          // kinematic entities with a velocity
  // Kinematic entities that asked for contact events also meet static geometry (an AGV's
  // bumper against a wall): once per frame, each (or its group) against the static quadtree.
  // sorted by id, with their physics: walked every frame, so neither a tree nor a lookup each
  std::vector<std::pair<EntityId, Physics*>> kinematic_listeners;
  void listen(EntityId id, Physics* ph) {
    auto it = std::lower_bound(kinematic_listeners.begin(), kinematic_listeners.end(), std::make_pair(id, ph),
                               [](const auto& a, const auto& b) { return a.first < b.first; });
    if (it == kinematic_listeners.end() || it->first != id) kinematic_listeners.insert(it, {id, ph});
    listener_queries_stale = true;
  }
  void unlisten(EntityId id) {
    auto it = std::lower_bound(kinematic_listeners.begin(), kinematic_listeners.end(), id,
                               [](const auto& a, EntityId b) { return a.first < b; });
    if (it != kinematic_listeners.end() && it->first == id) kinematic_listeners.erase(it);
    listener_queries_stale = true;
  }
  // What meets the statics each frame: a listener's geoms, or once its group's space (whose
  // members that do not listen are not let through by their collide bits).
  std::vector<dGeomID> listener_queries;
  bool listener_queries_stale = false;
  const std::vector<dGeomID>& queries_against_statics() {
    if (!listener_queries_stale) return listener_queries;
    listener_queries.clear();
    for (const auto& [id, ph] : kinematic_listeners)
      for (dGeomID g : ph->geoms) {
        dSpaceID s = dGeomGetSpace(g);
        listener_queries.push_back(s && s != kinematic ? reinterpret_cast<dGeomID>(s) : g);
      }
    // a group's space once (a search per geom was quadratic in a fleet of 10,000 listeners,
    // rebuilt whenever one is added); the order does not matter, the pairs are sorted
    std::sort(listener_queries.begin(), listener_queries.end());
    listener_queries.erase(std::unique(listener_queries.begin(), listener_queries.end()), listener_queries.end());
    listener_queries_stale = false;
    return listener_queries;
  }
  std::uint64_t frame = 0;      // the frame being stepped
  unsigned long rand_seed = 0;  // ODE's random state for this world's steps
  unsigned long initial_rand_seed = 0;
  std::unordered_set<std::uint64_t> touching, touching_before;
  std::unordered_map<EntityId, std::set<EntityId>> overlap;
  std::vector<PairEvent> pending;
  struct Candidate {
    unsigned long ka, kb;  // category bits (with the key) of each side, ka < kb
    dGeomID a, b;
    // one comparison of 128 bits, without a branch: the sort runs on every substep
    unsigned __int128 order() const { return (static_cast<unsigned __int128>(ka) << 64) | kb; }
    bool operator<(const Candidate& o) const { return order() < o.order(); }
  };
  std::vector<Candidate> candidates;  // of the broad phase, until collide_candidates

  static void near(void* data, dGeomID a, dGeomID b) {
    auto* self = static_cast<Impl*>(data);
    if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
      dSpaceCollide2(a, b, data, &Impl::near);
      return;
    }
    // the broad phase calls this for every overlapping pair: the tags only for two groups
    const unsigned long ka = dGeomGetCategoryBits(a), kb = dGeomGetCategoryBits(b);
    if ((ka & kb & kCatGrouped) && tag_of(a).group == tag_of(b).group) return;  // one robot's links
    if (ka < kb)
      self->candidates.push_back({ka, kb, a, b});
    else
      self->candidates.push_back({kb, ka, b, a});
  }

  // The broad phase hands pairs over in the order of its lists, which moving, added and removed
  // geoms reshuffle: contact joints made in that order would make the solver's result depend on
  // the world's history. In the order of (entity id, geom index) they depend on its state alone,
  // so a reset world repeats its first run.
  void collide_candidates() {
    std::sort(candidates.begin(), candidates.end());
    for (const auto& c : candidates) collide_pair(c);
    candidates.clear();
  }

  // The tags are read only for a pair that touches, or a side that may have moved without a body.
  void collide_pair(const Candidate& cand) {
    const dGeomID a = cand.a, b = cand.b;
    const EntityId ida = entity_of_bits(cand.ka), idb = entity_of_bits(cand.kb);
    if (ida == idb) return;
    const unsigned long both = (cand.ka | cand.kb) & kCatAll;
    const bool record = both & (kCatSensor | kCatListen);
    const bool physical = (both & kCatDynamic) && !(both & kCatSensor);
    if (!record && !physical) return;
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    bool awake_a = ba && dBodyIsEnabled(ba), awake_b = bb && dBodyIsEnabled(bb);
    // Something kinematic that moved this frame or the last counts as awake (it has no body).
    const bool moving_a = (cand.ka & kCatKinematic) && tag_of(a).entity->moved_frame + 1 >= frame;
    const bool moving_b = (cand.kb & kCatKinematic) && tag_of(b).entity->moved_frame + 1 >= frame;
    if (physical && !record && !awake_a && !awake_b && !moving_a && !moving_b) return;  // asleep on something still
    dContact c[64];
    const int want = physical ? std::min(max_contacts, 64) : 1;
    const int n = dCollide(a, b, want, &c[0].geom, sizeof(dContact));
    if (n <= 0) return;
    if (record) touching.insert(pair_key(ida, idb));
    if (!physical) return;
    // A moving kinematic entity wakes the sleeping bodies it touches, which ODE cannot do for a
    // geom without a body.
    if (ba && !awake_a && moving_b) dBodyEnable(ba);
    if (bb && !awake_b && moving_a) dBodyEnable(bb);
    const GeomTag *ta = &tag_of(a), *tb = &tag_of(b);
    for (int i = 0; i < n; ++i) {
      c[i].surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      c[i].surface.mu = std::min(ta->friction, tb->friction);
      c[i].surface.soft_erp = 0.2;
      c[i].surface.soft_cfm = 1e-5;
      const double rho = std::max(ta->rolling, tb->rolling);
      if (rho > 0) {
        c[i].surface.mode |= dContactRolling;
        c[i].surface.rho = c[i].surface.rho2 = rho;
        c[i].surface.rhoN = 0;
      }
      double e = std::max(ta->restitution, tb->restitution);
      if (e > 0) {
        c[i].surface.mode |= dContactBounce;
        c[i].surface.bounce = e;
        c[i].surface.bounce_vel = 0.05;
      }
      // A moving kinematic surface drags and lifts: its velocity becomes the contact's surface
      // motion, tangential (the body's motion relative to the surface, whichever geom the surface
      // is: see SurfaceMotionHoldsWhicheverSpaceIsLarger) and normal (the normal points
      // into g1: a surface that is g2 pushes along it, one that is g1 against it; see
      // KinematicVelocityLiftsWhatRestsOnIt). A vibrating feeder's plate throws its parts so.
      const Vec3* sv = ta->surface_velocity ? ta->surface_velocity : tb->surface_velocity;
      if (sv && !(ta->surface_velocity && tb->surface_velocity)) {
        const Vec3 nrm(c[i].geom.normal[0], c[i].geom.normal[1], c[i].geom.normal[2]);
        const double vn = sv->dot(nrm);
        // A kinematic surface has no ODE body; as g1 ODE swaps the joint's bodies (its reverse
        // flag), so the tangential motion is the body's relative to it either way round.
        const Vec3 vt = *sv - vn * nrm;
        const double speed = vt.norm();
        if (speed > 1e-9) {
          const Vec3 dir = vt / speed;
          c[i].surface.mode |= dContactFDir1 | dContactMotion1;
          c[i].fdir1[0] = dir.x();
          c[i].fdir1[1] = dir.y();
          c[i].fdir1[2] = dir.z();
          c[i].surface.motion1 = speed;
        }
        if (std::abs(vn) > 1e-9) {
          c[i].surface.mode |= dContactMotionN;
          c[i].surface.motionN = ta->surface_velocity ? -vn : vn;
        }
      }
      dJointID j = dJointCreateContact(world, contacts, &c[i]);
      dJointAttach(j, ba, bb);
    }
  }
};

World::World(const PhysicsSettings& s) : settings_(s), impl_(new Impl), rays_(new RayMirror) {
  ode_init_once();
  impl_->world = dWorldCreate();
  dWorldSetGravity(impl_->world, s.gravity.x(), s.gravity.y(), s.gravity.z());
  dWorldSetERP(impl_->world, s.erp);
  dWorldSetCFM(impl_->world, s.cfm);
  dWorldSetContactSurfaceLayer(impl_->world, 0.0005);
  dWorldSetContactMaxCorrectingVel(impl_->world, 1.0);
  dWorldSetQuickStepNumIterations(impl_->world, s.solver_iterations);
  if (s.auto_disable) {
    dWorldSetAutoDisableFlag(impl_->world, 1);
    dWorldSetAutoDisableLinearThreshold(impl_->world, 0.01);
    dWorldSetAutoDisableAngularThreshold(impl_->world, 0.01);
    dWorldSetAutoDisableSteps(impl_->world, 20);
  }
  impl_->dynamic = dSweepAndPruneSpaceCreate(nullptr, dSAP_AXES_XYZ);
  dVector3 c = {0, 0, 0, 0}, ext = {2 * s.static_extent, 2 * s.static_extent, 2 * s.static_extent, 0};
  impl_->statics = dQuadTreeSpaceCreate(nullptr, c, ext, 7);
  impl_->kinematic = dSweepAndPruneSpaceCreate(nullptr, dSAP_AXES_XYZ);  // mark_initial may choose a quadtree
  for (dSpaceID space : {impl_->dynamic, impl_->statics, impl_->kinematic}) dSpaceSetSublevel(space, Impl::kSpaceLevel);
  impl_->contacts = dJointGroupCreate(0);
  impl_->max_contacts = s.max_contacts;
}

World::~World() {
  for (auto& [id, ph] : impl_->phys)
    for (dGeomID g : ph.geoms) dGeomDestroy(g);
  for (auto& [m, d] : impl_->mesh_data) dGeomTriMeshDataDestroy(d);
  dJointGroupDestroy(impl_->contacts);
  dSpaceDestroy(impl_->dynamic);
  dSpaceDestroy(impl_->kinematic);
  dSpaceDestroy(impl_->statics);
  dWorldDestroy(impl_->world);
}

bool World::space_is_kinematic(const Entity& e) const {
  return e.spec.body != BodyType::Dynamic && !(e.static_chain && !e.spec.sensor) && !e.spec.sensor;
}

std::string World::name_of(EntityId id) const {
  const Entity* e = get(id);
  return e ? e->name() : std::string();
}

Entity& World::mut(EntityId id) {
  Entity* e = entities_.find(id);
  if (!e) throw std::invalid_argument("no entity with id " + std::to_string(id));
  return *e;
}

const Entity* World::get(EntityId id) const { return entities_.find(id); }

bool World::is_within(EntityId id, EntityId root) const {
  for (EntityId e = id; e != kNoEntity;) {
    if (e == root) return true;
    const Entity* en = get(e);
    e = en ? en->parent : kNoEntity;
  }
  return false;
}

const Entity* World::find(const std::string& name) const {
  auto f = by_name_.find(name);
  return f == by_name_.end() ? nullptr : get(f->second);
}

EntityId World::id_of(const std::string& name) const {
  auto f = by_name_.find(name);
  return f == by_name_.end() ? kNoEntity : f->second;
}

void World::for_each(const std::function<void(const Entity&)>& f) const {
  for (EntityId id : order_) f(entities_.at(id));
}

void World::writable(const char* what) const {
  if (read_only_)
    throw std::logic_error(std::string("cannot ") + what + " in " + read_only_ + ": the world is read-only there");
}

EntityId World::add(const EntitySpec& spec) { return add_as(spec, next_id_); }

EntityId World::add_as(const EntitySpec& spec_in, EntityId id) {
  writable("add an entity");
  EntitySpec spec = spec_in;
  const std::string what = "entity '" + spec.name + "'";
  if (auto bad = check_entity_spec(spec); !bad.empty()) throw std::invalid_argument(what + ": " + bad);
  if (by_name_.count(spec.name)) throw std::invalid_argument(what + ": the name is taken");
  spec.pose.q.normalize();
  EntityId parent = kNoEntity;
  if (!spec.parent.empty()) {
    parent = id_of(spec.parent);
    if (!parent) throw std::invalid_argument(what + ": no parent entity '" + spec.parent + "'");
  }
  Entity& ent = enter(std::move(spec), parent, id);
  try {
    create_physics(ent);
    place_in_physics(ent);
    // ODE's quadtree files a new geom at its root and moves it to its block on the next clean,
    // searching the root's list: 100,000 statics cleaned at once took minutes. One at a time,
    // the one to move is at the head of that list.
    if (ent.static_chain && !ent.spec.sensor) dSpaceClean(impl_->statics);
  } catch (const std::exception& err) {
    // ODE refused something our checks let through: take the half-made entity out again.
    const std::string why = err.what();
    remove(ent.id);
    throw std::invalid_argument(what + ": " + why);
  }
  if (!ent.spec.sensor && ent.spec.visible && !(ent.spec.visual.empty() && ent.spec.shapes.empty())) {
    rays_->add(ent.id, ent.spec.visual.empty() ? ent.spec.shapes : ent.spec.visual, ent.world);
    ent.in_rays = true;
  }
  ent.moved_frame = frame_;
  return ent.id;
}

// The entity in the world's books (ids, names, parents, creation order, what moves), before it
// has any physics or rays.
Entity& World::enter(EntitySpec spec, EntityId parent, EntityId id) {
  auto e = std::make_unique<Entity>();
  e->id = id;
  if (id >= next_id_) next_id_ = id + 1;
  e->parent = parent;
  e->local = spec.pose;
  const Pose parent_world = parent ? entities_.at(parent).world : Pose();
  e->world = parent_world * spec.pose;
  if (spec.body == BodyType::Dynamic && parent) {
    // Physics owns a dynamic body's pose: it starts where the parent put it, then is free.
    e->parent = kNoEntity;
    e->local = e->world;
    spec.parent.clear();
  }
  e->static_chain = spec.body == BodyType::Static && (!e->parent || entities_.at(e->parent).static_chain);
  e->spec = std::move(spec);
  Entity& ent = *e;
  if (ent.parent) entities_.at(ent.parent).children.push_back(ent.id);
  by_name_[ent.spec.name] = ent.id;
  order_.insert(ent.id);
  if (!ent.static_chain) moving_.insert(std::upper_bound(moving_.begin(), moving_.end(), ent.id), ent.id);
  entities_.insert(std::move(e));
  ++structure_version_;
  return ent;
}

// Its ODE side: a body (dynamic only), a geom per shape in the space of its kind, tags.
void World::create_physics(Entity& ent) {
  auto& ph = impl_->phys[ent.id];
  ent.physics = &ph;  // unordered_map nodes do not move
  const bool own_body = ent.spec.body == BodyType::Dynamic;
  unsigned long cat, collide;
  if (ent.spec.sensor) {
    cat = kCatSensor;
    collide = kCatDynamic | kCatKinematic;
  } else if (ent.spec.body == BodyType::Dynamic) {
    cat = kCatDynamic;
    collide = kCatAll;
  } else if (ent.static_chain) {
    cat = kCatStatic;
    collide = kCatDynamic;
  } else {
    cat = kCatKinematic;
    collide = kCatDynamic | kCatSensor;
  }
  if (ent.spec.contact_events && space_is_kinematic(ent)) impl_->listen(ent.id, &ph);
  if (ent.spec.contact_events) {
    cat |= kCatListen;
    if (!ent.spec.sensor) collide = kCatAll;  // sensors sense what moves, never static geometry
  }
  dSpaceID space = ent.spec.body == BodyType::Dynamic ? impl_->dynamic
                   : (ent.static_chain && !ent.spec.sensor)
                       ? impl_->statics
                       : impl_->kinematic_space_of(impl_->group_of(ent.spec.collision_group));

  if (own_body) {
    ph.body = dBodyCreate(impl_->world);
    if (ent.spec.body == BodyType::Dynamic) {
      dMass total;
      dMassSetZero(&total);
      double vol = 0;
      for (const auto& s : ent.spec.shapes) vol += s.volume();
      const double density = ent.spec.mass / std::max(vol, 1e-12);
      for (const auto& s : ent.spec.shapes) {
        dMass m;
        switch (s.kind) {
          case Shape::Kind::Box:
            dMassSetBox(&m, density, s.size.x(), s.size.y(), s.size.z());
            break;
          case Shape::Kind::Sphere:
            dMassSetSphere(&m, density, s.radius);
            break;
          case Shape::Kind::Cylinder:
            dMassSetCylinder(&m, density, 3, s.radius, s.length);
            break;
          case Shape::Kind::Capsule:
            dMassSetCapsule(&m, density, 3, s.radius, s.length);
            break;
          case Shape::Kind::Mesh: {
            Vec3 lo, hi;
            s.mesh->bounds(lo, hi);
            Vec3 d = (hi - lo).cwiseMax(Vec3::Constant(1e-4));
            dMassSetBox(&m, density, d.x(), d.y(), d.z());
            Vec3 mid = s.offset.q * ((lo + hi) / 2);
            dMassTranslate(&m, mid.x(), mid.y(), mid.z());
            break;
          }
        }
        dMatrix3 R;
        dQuaternion q;
        to_ode(s.offset.q, q);
        dRfromQ(R, q);
        dMassRotate(&m, R);
        dMassTranslate(&m, s.offset.p.x(), s.offset.p.y(), s.offset.p.z());
        dMassAdd(&total, &m);
      }
      ph.com = Vec3(total.c[0], total.c[1], total.c[2]);
      dMassTranslate(&total, -ph.com.x(), -ph.com.y(), -ph.com.z());  // ODE wants the body origin at the COM
      dMassAdjust(&total, ent.spec.mass);
      dBodySetMass(ph.body, &total);
      impl_->dynamic_ids.insert(std::upper_bound(impl_->dynamic_ids.begin(), impl_->dynamic_ids.end(), ent.id), ent.id);
      dBodySetAutoDisableFlag(ph.body, settings_.auto_disable ? 1 : 0);
    }
    dBodySetData(ph.body, reinterpret_cast<void*>(static_cast<std::uintptr_t>(ent.id)));
  }
  for (const auto& s : ent.spec.shapes) {
    dGeomID g = nullptr;
    switch (s.kind) {
      case Shape::Kind::Box:
        g = dCreateBox(space, s.size.x(), s.size.y(), s.size.z());
        break;
      case Shape::Kind::Sphere:
        g = dCreateSphere(space, s.radius);
        break;
      case Shape::Kind::Cylinder:
        g = dCreateCylinder(space, s.radius, s.length);
        break;
      case Shape::Kind::Capsule:
        g = dCreateCapsule(space, s.radius, s.length);
        break;
      case Shape::Kind::Mesh: {
        auto& data = impl_->mesh_data[s.mesh.get()];
        if (!data) {
          data = dGeomTriMeshDataCreate();
          dGeomTriMeshDataBuildSingle(data, s.mesh->vertices.data(), 3 * sizeof(float), int(s.mesh->vertex_count()),
                                      s.mesh->indices.data(), int(s.mesh->indices.size()), 3 * sizeof(unsigned));
          impl_->meshes_kept.push_back(s.mesh);
        }
        g = dCreateTriMesh(space, data, nullptr, nullptr, nullptr);
        break;
      }
    }
    GeomTag* tag = impl_->tag_pool.make(GeomTag{ent.id, int(ph.geoms.size()), cat, ent.spec.material.friction,
                                                ent.spec.material.restitution, ent.spec.material.rolling_friction, &ent,
                                                ent.spec.body == BodyType::Kinematic ? &ph.lin : nullptr,
                                                impl_->group_of(ent.spec.collision_group)});
    dGeomSetData(g, tag);
    // listed at once: should ODE throw below, remove() still finds the geom and its tag
    ph.geoms.push_back(g);
    ph.tags.push_back(tag);
    dGeomSetCategoryBits(g, category_bits(*tag));
    dGeomSetCollideBits(g, collide);
    if (ph.body) {
      dGeomSetBody(g, ph.body);
      const Pose rel = Pose(-ph.com, Quat::Identity()) * s.offset;
      dGeomSetOffsetPosition(g, rel.p.x(), rel.p.y(), rel.p.z());
      dQuaternion q;
      to_ode(rel.q, q);
      dGeomSetOffsetQuaternion(g, q);
    }
  }
  if (ph.geoms.size() == 1) {
    ph.only_geom = ph.geoms.front();
    ph.only_offset = ent.spec.shapes.front().offset;
  }
}

void World::remove(EntityId id) {
  writable("remove an entity");
  for (auto& f : remove_listeners_) f(id);
  if (!entities_.contains(id)) return;  // a listener removed it already
  Entity& e = mut(id);
  for (EntityId c : std::vector<EntityId>(e.children)) remove(c);
  if (e.parent) {
    auto& sib = entities_.at(e.parent).children;
    sib.erase(std::remove(sib.begin(), sib.end(), id), sib.end());
  }
  auto f = impl_->phys.find(id);
  if (f != impl_->phys.end()) {
    dSpaceID space = f->second.geoms.empty() ? nullptr : dGeomGetSpace(f->second.geoms[0]);
    for (dGeomID g : f->second.geoms) dGeomDestroy(g);
    for (GeomTag* t : f->second.tags) impl_->tag_pool.release(t);
    if (space) impl_->drop_if_empty(space);
    if (f->second.body) dBodyDestroy(f->second.body);
    impl_->phys.erase(f);
  }
  impl_->driven.erase(id);
  impl_->unlisten(id);
  auto& dyn = impl_->dynamic_ids;
  auto it = std::lower_bound(dyn.begin(), dyn.end(), id);
  if (it != dyn.end() && *it == id) dyn.erase(it);
  // Whatever it touched stops touching it: report the ends now, sorted.
  std::vector<std::uint64_t> gone;
  for (auto key : impl_->touching_before)
    if (EntityId(key >> 32) == id || EntityId(key & 0xffffffffu) == id) gone.push_back(key);
  std::sort(gone.begin(), gone.end());
  for (auto key : gone) {
    impl_->touching_before.erase(key);
    EntityId a = EntityId(key >> 32), b = EntityId(key & 0xffffffffu);
    impl_->pending.push_back({false, a, b, name_of(a), name_of(b)});
    impl_->overlap[a].erase(b);
    impl_->overlap[b].erase(a);
  }
  impl_->overlap.erase(id);
  rays_->remove(id);
  by_name_.erase(e.spec.name);
  order_.erase(id);
  auto mv = std::lower_bound(moving_.begin(), moving_.end(), id);
  if (mv != moving_.end() && *mv == id) moving_.erase(mv);
  entities_.erase(id);
  ++structure_version_;
}

void World::place_in_physics(Entity& e) {
  auto& ph = *static_cast<Impl::Physics*>(e.physics);
  if (ph.body) {
    const Vec3 p = e.world * ph.com;
    dBodySetPosition(ph.body, p.x(), p.y(), p.z());
    dQuaternion q;
    to_ode(e.world.q, q);
    dBodySetQuaternion(ph.body, q);
    return;
  }
  if (ph.geoms.size() == 1) {
    place_geom(ph.only_geom, e.world * ph.only_offset);
    return;
  }
  for (size_t i = 0; i < ph.geoms.size(); ++i) place_geom(ph.geoms[i], e.world * e.spec.shapes[i].offset);
}

void World::update_subtree(Entity& e, bool self_moved) {
  if (self_moved) {
    e.world = e.parent ? entities_.at(e.parent).world * e.local : e.local;
    place_in_physics(e);
  }
  if (e.in_rays && !e.rays_stale) {
    e.rays_stale = true;
    rays_stale_.push_back(e.id);
  }
  for (EntityId c : e.children) update_subtree(entities_.at(c), true);
}

void World::set_local_pose(EntityId id, const Pose& local) {
  writable("move an entity");
  Entity& e = mut(id);
  if (!local.finite()) throw std::invalid_argument("entity '" + e.name() + "': pose is not finite");
  if (local.p.cwiseAbs().maxCoeff() > SceneLimits::coordinate)
    throw std::invalid_argument("entity '" + e.name() + "': position beyond the " + num(SceneLimits::coordinate) +
                                " m a scene may span");
  if (e.spec.body == BodyType::Static)
    throw std::invalid_argument("entity '" + e.name() + "' is static: make it kinematic to move it");
  e.local = local;
  mark_moved(e, frame_ + 1);  // seen by the next /tf publication
  update_subtree(e, true);
  auto& ph = *static_cast<Impl::Physics*>(e.physics);
  if (ph.body && is_active(e.id)) dBodyEnable(ph.body);  // a pooled body stays out of service
}

void World::set_world_pose(EntityId id, const Pose& w) {
  Entity& e = mut(id);
  const Pose parent = e.parent ? entities_.at(e.parent).world : Pose();
  set_local_pose(id, parent.inverse() * w);
}

const Pose& World::world_pose(EntityId id) const {
  const Entity* e = entities_.find(id);
  if (!e) throw std::invalid_argument("no entity with id " + std::to_string(id));
  return e->world;
}

void World::set_velocity(EntityId id, const Vec3& lin, const Vec3& ang) {
  writable("set a velocity");
  Entity& e = mut(id);
  if (!lin.allFinite() || !ang.allFinite())
    throw std::invalid_argument("entity '" + e.name() + "': velocity is not finite");
  if (lin.norm() > SceneLimits::max_speed || ang.norm() > SceneLimits::max_spin)
    throw std::invalid_argument("entity '" + e.name() + "': velocity beyond " + num(SceneLimits::max_speed) +
                                " m/s or " + num(SceneLimits::max_spin) + " rad/s");
  if (e.spec.body == BodyType::Static)
    throw std::invalid_argument("entity '" + e.name() + "' is static and cannot move");
  auto& ph = *static_cast<Impl::Physics*>(e.physics);
  if (ph.body) {
    dBodySetLinearVel(ph.body, lin.x(), lin.y(), lin.z());
    dBodySetAngularVel(ph.body, ang.x(), ang.y(), ang.z());
    dBodyEnable(ph.body);
    return;
  }
  ph.lin = lin;
  ph.ang = ang;
  ph.velocity_driven = lin.squaredNorm() > 0 || ang.squaredNorm() > 0;
  if (ph.velocity_driven)
    impl_->driven.insert(id);
  else
    impl_->driven.erase(id);
}

Vec3 World::linear_velocity(EntityId id) const {
  auto f = impl_->phys.find(id);
  if (f == impl_->phys.end()) return Vec3::Zero();
  if (!f->second.body) return f->second.lin;
  const dReal* v = dBodyGetLinearVel(f->second.body);
  return Vec3(v[0], v[1], v[2]);
}

Vec3 World::angular_velocity(EntityId id) const {
  auto f = impl_->phys.find(id);
  if (f == impl_->phys.end()) return Vec3::Zero();
  if (!f->second.body) return f->second.ang;
  const dReal* v = dBodyGetAngularVel(f->second.body);
  return Vec3(v[0], v[1], v[2]);
}

void World::set_active(EntityId id, bool active) {
  writable("take a body in or out of service");
  Entity& e = mut(id);
  auto& ph = impl_->phys[id];
  if (!ph.body) throw std::invalid_argument("entity '" + e.name() + "' is not a dynamic body");
  auto& dyn = impl_->dynamic_ids;
  auto it = std::lower_bound(dyn.begin(), dyn.end(), id);
  const bool listed = it != dyn.end() && *it == id;
  // Out of service, its geoms leave the broad phase altogether: a disabled geom is still
  // walked by ODE's space queries, and a pool of parked bodies made every query pay for it.
  if (active) {
    for (dGeomID g : ph.geoms) {
      if (!dGeomGetSpace(g)) dSpaceAdd(impl_->dynamic, g);
      dGeomEnable(g);
    }
    dBodySetLinearVel(ph.body, 0, 0, 0);
    dBodySetAngularVel(ph.body, 0, 0, 0);
    dBodyEnable(ph.body);
    if (!listed) dyn.insert(it, id);
  } else {
    for (dGeomID g : ph.geoms) {
      dGeomDisable(g);
      if (dGeomGetSpace(g)) dSpaceRemove(impl_->dynamic, g);
    }
    dBodyDisable(ph.body);
    if (listed) dyn.erase(it);
  }
}

bool World::is_active(EntityId id) const {
  auto& dyn = impl_->dynamic_ids;
  return std::binary_search(dyn.begin(), dyn.end(), id);
}

// A collision query of `id`'s geoms against every space, now (no physics step needed): `pair`
// gets (its geom's tag, the other's, its geom, the other) for each pair of geoms of two
// entities, sensors left out.
template <class F>
void World::query_geoms(EntityId id, F&& pair) const {
  struct Query {
    EntityId self;
    F* pair;
    static void cb(void* data, dGeomID a, dGeomID b) {
      auto* q = static_cast<Query*>(data);
      if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
        dSpaceCollide2(a, b, data, &Query::cb);
        return;
      }
      auto* ta = static_cast<GeomTag*>(dGeomGetData(a));
      auto* tb = static_cast<GeomTag*>(dGeomGetData(b));
      if (ta->id == tb->id || (ta->cat & kCatSensor) || (tb->cat & kCatSensor)) return;
      if (ta->id == q->self)
        (*q->pair)(*tb, a, b);
      else
        (*q->pair)(*ta, b, a);
    }
  };
  auto f = impl_->phys.find(id);
  if (f == impl_->phys.end()) return;
  Query q{id, &pair};
  for (dGeomID g : f->second.geoms) {
    const bool was = dGeomIsEnabled(g);
    dGeomEnable(g);
    for (dSpaceID s : {impl_->dynamic, impl_->kinematic, impl_->statics}) {
      dSpaceClean(s);  // geoms added or moved since the last step are not yet in its lists
      dSpaceCollide2(g, reinterpret_cast<dGeomID>(s), &q, &Query::cb);
    }
    if (!was) dGeomDisable(g);
  }
}

std::vector<EntityId> World::touching_now(EntityId id) const {
  std::set<EntityId> found;
  query_geoms(id, [&](const GeomTag& other, dGeomID mine, dGeomID theirs) {
    dContactGeom c;
    if (dCollide(mine, theirs, 1, &c, sizeof c) > 0) found.insert(other.id);
  });
  found.erase(id);
  return std::vector<EntityId>(found.begin(), found.end());
}

World::Overlap World::deepest_overlap(EntityId id) const {
  Overlap deepest;
  query_geoms(id, [&](const GeomTag& other, dGeomID mine, dGeomID theirs) {
    dContactGeom c[8];
    const int n = dCollide(mine, theirs, 8, c, sizeof(dContactGeom));
    for (int i = 0; i < n; ++i)
      if (c[i].depth > deepest.depth) deepest = {c[i].depth, other.id};
  });
  return deepest;
}

bool World::is_awake(EntityId id) const {
  auto f = impl_->phys.find(id);
  return f != impl_->phys.end() && f->second.body && dBodyIsEnabled(f->second.body);
}

void World::step(int substeps, std::uint64_t frame) {
  frame_ = frame;
  impl_->frame = frame;
  impl_->touching.clear();
  // Kinematic entities with a velocity move on every substep (in their parent's frame), so that
  // what they lift or drag stays in contact with them within the frame.
  auto advance_driven = [&](double dt) {
    for (EntityId id : impl_->driven) {
      Entity& e = entities_.at(id);
      const auto& ph = *static_cast<const Impl::Physics*>(e.physics);
      const Quat parent_q = e.parent ? entities_.at(e.parent).world.q : Quat::Identity();
      e.local.p += parent_q.conjugate() * ph.lin * dt;
      const double angle = ph.ang.norm() * dt;
      if (angle > 0) {
        const Vec3 axis = parent_q.conjugate() * ph.ang.normalized();
        e.local.q = (Eigen::AngleAxisd(angle, axis) * e.local.q).normalized();
      }
      mark_moved(e, frame);
      update_subtree(e, true);
    }
  };
  for (int i = 0; i < substeps; ++i) {
    advance_driven(settings_.physics_dt);
    if (!impl_->dynamic_ids.empty()) {
      dSpaceCollide(impl_->dynamic, impl_.get(), &Impl::near);
      dSpaceCollide2(reinterpret_cast<dGeomID>(impl_->dynamic), reinterpret_cast<dGeomID>(impl_->kinematic),
                     impl_.get(), &Impl::near);
      dSpaceCollide2(reinterpret_cast<dGeomID>(impl_->dynamic), reinterpret_cast<dGeomID>(impl_->statics), impl_.get(),
                     &Impl::near);
      impl_->collide_candidates();
      // QuickStep shuffles its constraints with ODE's one global random state: each world
      // keeps its own, so that a run repeats whatever other worlds the process has stepped.
      dRandSetSeed(impl_->rand_seed);
      dWorldQuickStep(impl_->world, settings_.physics_dt);
      impl_->rand_seed = dRandGetSeed();
      dJointGroupEmpty(impl_->contacts);
    }
  }
  // Kinematic entities and sensors among themselves: once per frame is what sensing needs.
  dSpaceCollide(impl_->kinematic, impl_.get(), &Impl::near);
  for (dGeomID q : impl_->queries_against_statics())
    dSpaceCollide2(q, reinterpret_cast<dGeomID>(impl_->statics), impl_.get(), &Impl::near);
  impl_->collide_candidates();
  // Bring entities in line with their bodies.
  auto sync = [&](EntityId id, Impl::Physics& ph) {
    Entity& e = entities_.at(id);
    const dReal* p = dBodyGetPosition(ph.body);
    const dReal* q = dBodyGetQuaternion(ph.body);
    Quat rot(q[0], q[1], q[2], q[3]);
    rot.normalize();
    e.world = Pose(Vec3(p[0], p[1], p[2]) - rot * ph.com, rot);
    if (e.parent)
      e.local = entities_.at(e.parent).world.inverse() * e.world;
    else
      e.local = e.world;
    mark_moved(e, frame);
    update_subtree(e, false);
  };
  for (EntityId id : impl_->dynamic_ids) {
    auto& ph = impl_->phys[id];
    if (dBodyIsEnabled(ph.body)) sync(id, ph);
  }
  // Contact begin/end against the previous frame.
  std::vector<std::uint64_t> begun, ended;
  for (auto k : impl_->touching)
    if (!impl_->touching_before.count(k)) begun.push_back(k);
  for (auto k : impl_->touching_before)
    if (!impl_->touching.count(k)) ended.push_back(k);
  std::sort(begun.begin(), begun.end());
  std::sort(ended.begin(), ended.end());
  for (auto k : ended) {
    EntityId a = EntityId(k >> 32), b = EntityId(k & 0xffffffffu);
    impl_->pending.push_back({false, a, b, name_of(a), name_of(b)});
    impl_->overlap[a].erase(b);
    impl_->overlap[b].erase(a);
  }
  for (auto k : begun) {
    EntityId a = EntityId(k >> 32), b = EntityId(k & 0xffffffffu);
    impl_->pending.push_back({true, a, b, name_of(a), name_of(b)});
    impl_->overlap[a].insert(b);
    impl_->overlap[b].insert(a);
  }
  std::swap(impl_->touching, impl_->touching_before);
}

void World::choose_broad_phase() {
  // The broad phase for what devices move: a sweep along x is cheapest for hundreds of geoms,
  // but it tests every pair that shares an x interval, and a fleet on a grid shares them by the
  // column (10,000 AGVs: 100 a column, the cost per AGV rose 3x from 1,000). A quadtree costs a
  // traversal each frame (0.03 ms: the idle demonstrator's frame 0.047 ms became 0.08) and
  // scales. It spans the geoms as they are, so a fleet that grew to half as many again (devices
  // added while running) gets a tree over where it is now: a geom outside the tree's extents is
  // kept at its root, where every pair is tested (10,000 trolleys on a 9 x 7 km loop: 0.58 s).
  const int n = dSpaceGetNumGeoms(impl_->kinematic);
  const bool quad = dSpaceGetClass(impl_->kinematic) == dQuadTreeSpaceClass;
  if (n <= kQuadtreeAbove || (quad && 2 * n < 3 * quadtree_built_for_)) return;
  std::vector<dGeomID> geoms;  // a quadtree cannot list its geoms (dSpaceGetGeom): the entities can
  for (EntityId id : order_)   // in creation order, as the world does everything that could matter
    for (dGeomID g : static_cast<const Impl::Physics*>(entities_.at(id).physics)->geoms)
      if (dGeomGetSpace(g) == impl_->kinematic) geoms.push_back(g);
  for (const auto& [group, space] : impl_->group_spaces) geoms.push_back(reinterpret_cast<dGeomID>(space));
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (dGeomID g : geoms) {
    dReal aabb[6];
    dGeomGetAABB(g, aabb);
    lo = lo.cwiseMin(Vec3(aabb[0], aabb[2], aabb[4]));
    hi = hi.cwiseMax(Vec3(aabb[1], aabb[3], aabb[5]));
  }
  const Vec3 mid = (lo + hi) / 2, half = ((hi - lo) / 2).array() * 1.2 + 10.0;
  dVector3 c = {mid.x(), mid.y(), mid.z(), 0}, ext = {2 * half.x(), 2 * half.y(), 2 * half.z(), 0};
  dSpaceID tree = dQuadTreeSpaceCreate(nullptr, c, ext, 7);
  dSpaceSetSublevel(tree, Impl::kSpaceLevel);
  for (dGeomID g : geoms) {
    dSpaceRemove(impl_->kinematic, g);
    dSpaceAdd(tree, g);
  }
  dSpaceDestroy(impl_->kinematic);
  impl_->kinematic = tree;
  quadtree_built_for_ = n;
}

void World::mark_initial() {
  choose_broad_phase();
  sync_rays();
  rays_->commit();
  initial_.clear();
  mark_initial_since(0);
  impl_->initial_rand_seed = impl_->rand_seed;
  marked_ = true;
}

void World::mark_initial_since(EntityId first) {
  for (auto it = order_.lower_bound(first); it != order_.end(); ++it) {
    const Entity& e = entities_.at(*it);
    initial_[*it] = Marked{e.spec, e.local, linear_velocity(*it), angular_velocity(*it),
                           e.spec.body != BodyType::Dynamic || is_active(*it)};
  }
}

void World::restore_initial() {
  writable("reset the world");
  if (!marked_) throw std::logic_error("restore_initial: the world was never marked");
  // what was made since goes, newest first (so a child goes before its parent)
  std::vector<EntityId> made;
  for (EntityId id : order_)
    if (!initial_.count(id)) made.push_back(id);
  for (auto it = made.rbegin(); it != made.rend(); ++it)
    if (entities_.contains(*it)) remove(*it);
  // what was removed since comes back under its id, parents first (a parent's id is smaller)
  for (const auto& [id, m] : initial_)
    if (!entities_.contains(id)) {
      EntitySpec spec = m.spec;
      spec.pose = m.local;
      add_as(spec, id);
    }
  for (const auto& [id, m] : initial_) {
    Entity& e = entities_.at(id);
    if (e.static_chain) continue;  // never moved
    e.local = m.local;
    mark_moved(e, frame_ + 1);
    update_subtree(e, true);
    auto& ph = impl_->phys[id];
    if (ph.body) {
      // a fresh count of the steps it has been still: ODE's sleep bookkeeping starts over
      dBodySetAutoDisableDefaults(ph.body);
      dBodySetAutoDisableFlag(ph.body, settings_.auto_disable ? 1 : 0);
      set_active(id, m.active);
      if (m.active) {
        dBodySetLinearVel(ph.body, m.lin.x(), m.lin.y(), m.lin.z());
        dBodySetAngularVel(ph.body, m.ang.x(), m.ang.y(), m.ang.z());
      }
      dBodySetForce(ph.body, 0, 0, 0);
      dBodySetTorque(ph.body, 0, 0, 0);
    } else if (e.spec.body == BodyType::Kinematic) {
      set_velocity(id, m.lin, m.ang);
    }
  }
  impl_->touching.clear();
  impl_->touching_before.clear();
  impl_->overlap.clear();
  impl_->pending.clear();
  impl_->rand_seed = impl_->initial_rand_seed;
  ++structure_version_;
}

std::vector<World::PairEvent> World::take_pair_events() {
  std::vector<PairEvent> out;
  out.swap(impl_->pending);
  return out;
}

std::vector<EntityId> World::overlaps(EntityId id) const {
  auto f = impl_->overlap.find(id);
  if (f == impl_->overlap.end()) return {};
  return std::vector<EntityId>(f->second.begin(), f->second.end());
}

void World::set_contact_events(EntityId id, bool on) {
  writable("ask for contact events");
  Entity& e = mut(id);
  if (e.spec.contact_events == on) return;
  e.spec.contact_events = on;
  if (on && space_is_kinematic(e) && !e.spec.sensor) impl_->listen(id, &impl_->phys[id]);
  if (!on) impl_->unlisten(id);
  auto& ph = impl_->phys[id];
  for (size_t i = 0; i < ph.geoms.size(); ++i) {
    GeomTag& tag = *ph.tags[i];
    tag.cat = on ? (tag.cat | kCatListen) : (tag.cat & ~kCatListen);
    dGeomSetCategoryBits(ph.geoms[i], category_bits(tag));
    if (on && !e.spec.sensor) dGeomSetCollideBits(ph.geoms[i], kCatAll);
  }
}

void World::sync_rays() const {
  for (EntityId id : rays_stale_) {
    Entity* e = entities_.find(id);
    if (!e) continue;  // removed since
    e->rays_stale = false;
    rays_->move(id, e->world);
  }
  rays_stale_.clear();
}

std::optional<RayHit> World::raycast(const Vec3& o, const Vec3& d, double max_distance, EntityId ignore) const {
  sync_rays();
  if (ignore == kNoEntity) return rays_->cast(o, d, max_distance, nullptr);
  const RaySkip skip = [ignore](EntityId id) { return id == ignore; };
  return rays_->cast(o, d, max_distance, &skip);
}

std::vector<std::optional<RayHit>> World::raycast_batch(const std::vector<Vec3>& o, const std::vector<Vec3>& d,
                                                        double max_distance, const RaySkip* skip) const {
  if (o.size() != d.size()) throw std::invalid_argument("raycast_batch: origins and directions differ in count");
  sync_rays();
  std::vector<std::optional<RayHit>> out(o.size());
  for (size_t i = 0; i < o.size(); ++i) out[i] = rays_->cast(o[i], d[i], max_distance, skip);
  return out;
}

std::shared_ptr<const RayView> World::freeze_rays() const {
  sync_rays();
  return rays_->freeze();
}

void World::add_region(const Region& r) {
  writable("add a region");
  if (region(r.name)) throw std::invalid_argument("region '" + r.name + "': the name is taken");
  regions_.push_back(r);
}

const Region* World::region(const std::string& name) const {
  for (const auto& r : regions_)
    if (r.name == name) return &r;
  return nullptr;
}

}  // namespace emu
