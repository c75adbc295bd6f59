#include "emulator/workpieces.hpp"

#include <algorithm>
#include <stdexcept>

#include "emulator/params.hpp"

namespace emu {

namespace {
const Pose kParked(Vec3(0, 0, -1000), Quat::Identity());  // where free bodies wait, inactive
}

const char* workpiece_state_name(WorkpieceManager::State s) {
  switch (s) {
    case WorkpieceManager::State::Waiting:
      return "waiting";
    case WorkpieceManager::State::Dynamic:
      return "dynamic";
    case WorkpieceManager::State::Frozen:
      return "frozen";
  }
  return "?";
}

WorkpieceManager::WorkpieceManager(World& world, EventLog& events, WorkpieceSettings settings)
    : world_(world), events_(events), settings_(settings) {
  world_.add_remove_listener([this](EntityId e) { on_remove(e); });
}

void WorkpieceManager::add_type(const WorkpieceType& t) {
  if (types_.count(t.name)) throw ConfigError("workpiece type '" + t.name + "' is defined twice");
  if (t.body.empty()) throw ConfigError("workpiece type '" + t.name + "' has no body shapes");
  types_[t.name] = t;
  Pool& pool = pools_[t.name];
  // the pool made at start is within the scene's max_bodies too
  for (int i = 0; i < std::min(t.pool, settings_.max_bodies); ++i) add_body(t);
  std::reverse(pool.free.begin(), pool.free.end());  // hand out body 1 first
}

void WorkpieceManager::add_body(const WorkpieceType& t) {
  Pool& pool = pools_[t.name];
  EntitySpec b;
  b.name = "body_pool/" + t.name + "/" + std::to_string(pool.all.size() + 1);
  b.body = BodyType::Dynamic;
  b.shapes = t.body;
  b.mass = t.mass;
  b.material = t.material;
  b.visible = false;  // the skin is what is seen
  // So that its support is known when it settles. Types that never settle skip it: a pile of
  // O-rings would otherwise book every ring-ring contact of every physics step.
  b.contact_events = t.settle;
  b.pose = kParked;
  const EntityId id = world_.add(b);
  world_.set_active(id, false);
  pool.all.push_back(id);
  pool.free.push_back(id);
}

void WorkpieceManager::return_body(Workpiece& w) {
  if (!w.body) return;
  by_entity_.erase(w.body);
  world_.set_active(w.body, false);
  world_.set_world_pose(w.body, kParked);
  pools_[w.type].free.push_back(w.body);
  w.body = kNoEntity;
}

const WorkpieceType* WorkpieceManager::type(const std::string& name) const {
  auto f = types_.find(name);
  return f == types_.end() ? nullptr : &f->second;
}

std::vector<std::string> WorkpieceManager::type_names() const {
  std::vector<std::string> v;
  for (const auto& [n, t] : types_) v.push_back(n);
  return v;
}

EntityId WorkpieceManager::make_skin(const Workpiece& w, const Pose& world_pose, EntityId parent, bool with_collision) {
  const WorkpieceType& t = types_.at(w.type);
  EntitySpec s;
  s.name = skin_name(w.id);
  s.body = BodyType::Static;                    // relative to its parent: the body that moves it, or its support
  s.visual = t.skin.empty() ? t.body : t.skin;  // no skin given: it looks like its body
  if (with_collision) {
    s.shapes = t.body;
    s.material = t.material;
  }
  s.tags["workpiece_type"] = t.name;
  s.tags["workpiece_id"] = std::to_string(w.id);
  s.tags["color"] = t.color;
  const Pose parent_world = parent ? world_.world_pose(parent) : Pose();
  s.parent = parent ? world_.get(parent)->name() : "";
  s.pose = parent_world.inverse() * world_pose;
  return world_.add(s);
}

std::uint32_t WorkpieceManager::create(const std::string& type_name, const Pose& pose, const std::string& by) {
  if (!types_.count(type_name)) {
    std::string known;
    for (const auto& n : type_names()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown workpiece type '" + type_name + "' (known: " + known + ")");
  }
  if (!pose.finite()) throw std::invalid_argument("workpiece pose is not finite");
  Workpiece w;
  w.id = next_id_++;
  w.type = type_name;
  // (2)-(3) a new skin comes to existence where it was ordered
  w.skin = make_skin(w, pose, kNoEntity, false);
  by_entity_[w.skin] = w.id;
  events_.write("workpieces", "created",
                JsonFields().add("workpiece", long(w.id)).add("type", type_name).add("by", by));
  auto& ref = pieces_[w.id] = w;
  active_.insert(w.id);
  // (4) the skin reports to the manager, which has the pool attach a body
  attach(ref);
  return ref.id;
}

void WorkpieceManager::attach(Workpiece& w) {
  Pool& pool = pools_[w.type];
  // (5)-(6) the pool allocates a free body of the right type (more are made while under the cap)
  if (pool.free.empty()) {
    if (int(pool.all.size()) >= settings_.max_bodies) {
      // said once: update() tries again only when a body is free
      events_.write("workpieces", "waiting",
                    JsonFields()
                        .add("workpiece", long(w.id))
                        .add("type", w.type)
                        .add("why", "all " + std::to_string(settings_.max_bodies) + " bodies in use (max_bodies)"));
      set_state(w, State::Waiting);
      return;  // it waits where it is; update() tries again when a body comes back
    }
    add_body(types_.at(w.type));
  }
  const EntityId body = pool.free.back();
  pool.free.pop_back();
  // (7)-(9) the body is handed the skin, takes its pose
  const Pose pose = world_.world_pose(w.skin);
  world_.set_world_pose(body, pose);
  // Released in collision? Then it is an attachment: freeze at once onto what it touches.
  std::vector<EntityId> touching;
  for (EntityId e : world_.touching_now(body))
    if (e != w.skin && !(going_ && in_subtree(e, going_))) touching.push_back(e);  // not what is being removed
  if (!touching.empty()) {
    pool.free.push_back(body);
    world_.set_world_pose(body, kParked);
    w.body = kNoEntity;
    freeze_onto(w, touching.front(), "released_in_collision");
    return;
  }
  // (10) the skin is parented to the body, (11) dynamics resume
  by_entity_.erase(w.skin);
  world_.remove(w.skin);
  world_.set_active(body, true);
  w.body = body;
  w.skin = make_skin(w, pose, body, false);
  by_entity_[w.skin] = w.id;
  by_entity_[body] = w.id;
  set_state(w, State::Dynamic);
  w.still_for = 0;
  events_.write("workpieces", "dynamic",
                JsonFields().add("workpiece", long(w.id)).add("body", world_.get(body)->name()));
}

EntityId WorkpieceManager::support_of(const Workpiece& w) const {
  // What it rests on: prefer things that do not move by themselves (static, kinematic, frozen
  // skins) over other free bodies; among equals the lowest id, so runs repeat.
  EntityId best = kNoEntity;
  for (EntityId e : world_.overlaps(w.body)) {
    const Entity* ent = world_.get(e);
    if (!ent || e == w.skin || ent->spec.sensor) continue;
    const bool free_body = ent->spec.body == BodyType::Dynamic;
    if (best == kNoEntity || (!free_body && world_.get(best)->spec.body == BodyType::Dynamic)) best = e;
  }
  // resting on another moving workpiece: its skin, so that they ride together when it freezes
  if (best && world_.get(best)->spec.body == BodyType::Dynamic) {
    auto f = by_entity_.find(best);
    if (f != by_entity_.end()) best = pieces_.at(f->second).skin;
  }
  return best;
}

void WorkpieceManager::freeze_onto(Workpiece& w, EntityId onto, const char* why) {
  const Pose pose = world_.world_pose(w.skin);
  by_entity_.erase(w.skin);
  world_.remove(w.skin);
  return_body(w);
  w.skin = make_skin(w, pose, onto, true);
  by_entity_[w.skin] = w.id;
  w.support = onto;
  set_state(w, State::Frozen);
  events_.write(
      "workpieces", "frozen",
      JsonFields().add("workpiece", long(w.id)).add("onto", onto ? world_.get(onto)->name() : "world").add("why", why));
}

void WorkpieceManager::freeze(std::uint32_t id, EntityId onto) {
  auto f = pieces_.find(id);
  if (f == pieces_.end()) throw std::invalid_argument("no workpiece " + std::to_string(id));
  if (onto && !world_.get(onto)) throw std::invalid_argument("freeze: no such entity");
  freeze_onto(f->second, onto, "asked");
}

void WorkpieceManager::unfreeze(std::uint32_t id) {
  auto f = pieces_.find(id);
  if (f == pieces_.end()) throw std::invalid_argument("no workpiece " + std::to_string(id));
  Workpiece& w = f->second;
  if (w.state != State::Frozen) return;
  const Pose pose = world_.world_pose(w.skin);
  by_entity_.erase(w.skin);
  world_.remove(w.skin);
  w.skin = make_skin(w, pose, kNoEntity, false);
  by_entity_[w.skin] = w.id;
  w.support = kNoEntity;
  events_.write("workpieces", "unfrozen", JsonFields().add("workpiece", long(w.id)));
  // With no collision shapes of its own now, it is not in collision with its old support; the
  // body that takes over may be, though: then it is an attachment again (the paper's rule).
  attach(w);
}

void WorkpieceManager::destroy(std::uint32_t id, const std::string& reason) {
  auto f = pieces_.find(id);
  if (f == pieces_.end()) throw std::invalid_argument("no workpiece " + std::to_string(id));
  Workpiece w = f->second;
  pieces_.erase(f);
  active_.erase(id);
  by_entity_.erase(w.skin);
  if (world_.get(w.skin)) world_.remove(w.skin);
  return_body(w);
  events_.write("workpieces", "destroyed", JsonFields().add("workpiece", long(id)).add("reason", reason));
}

void WorkpieceManager::update(double dt) {
  // Only what moves or waits is looked at: frozen workpieces cost nothing per frame.
  const std::vector<std::uint32_t> active(active_.begin(), active_.end());
  if (settings_.freeze) {
    for (std::uint32_t id : active) {
      Workpiece& w = pieces_.at(id);
      if (w.state != State::Dynamic || !types_.at(w.type).settle) continue;
      const bool still = !world_.is_awake(w.body) || (world_.linear_velocity(w.body).norm() < settings_.settle_speed &&
                                                      world_.angular_velocity(w.body).norm() < settings_.settle_spin);
      w.still_for = still ? w.still_for + dt : 0;
      if (w.still_for >= settings_.settle_time) freeze_onto(w, support_of(w), "settled");
    }
  }
  for (std::uint32_t id : active) {
    auto f = pieces_.find(id);
    if (f != pieces_.end() && f->second.state == State::Waiting && !pools_[f->second.type].free.empty())
      attach(f->second);
  }
}

bool WorkpieceManager::in_subtree(EntityId x, EntityId root) const {
  for (const Entity* e = world_.get(x); e; e = e->parent ? world_.get(e->parent) : nullptr)
    if (e->id == root) return true;
  return false;
}

void WorkpieceManager::on_remove(EntityId e) {
  if (removing_) return;
  removing_ = true;
  // A support goes: what was frozen onto it (or onto what rides on it) falls again.
  // Only e's subtree is looked at, so removing one thing costs what it carries, not the plant.
  std::vector<std::uint32_t> orphans;
  std::vector<EntityId> stack;
  if (const Entity* root = world_.get(e)) stack = root->children;
  while (!stack.empty()) {
    const EntityId d = stack.back();
    stack.pop_back();
    const Entity* ent = world_.get(d);
    if (!ent) continue;
    auto f = by_entity_.find(d);
    if (f != by_entity_.end()) {
      const Workpiece& w = pieces_.at(f->second);
      if (w.state == State::Frozen && w.skin == d) orphans.push_back(w.id);
    }
    stack.insert(stack.end(), ent->children.begin(), ent->children.end());
  }
  std::sort(orphans.begin(), orphans.end());
  going_ = e;
  for (auto id : orphans) unfreeze(id);
  going_ = kNoEntity;
  // A workpiece's own skin removed by someone else: the workpiece is gone.
  auto f = by_entity_.find(e);
  if (f != by_entity_.end() && pieces_.count(f->second) && pieces_.at(f->second).skin == e) {
    const std::uint32_t id = f->second;
    removing_ = false;
    Workpiece w = pieces_.at(id);
    pieces_.erase(id);
    active_.erase(id);
    by_entity_.erase(e);
    return_body(w);
    events_.write("workpieces", "destroyed", JsonFields().add("workpiece", long(id)).add("reason", "removed"));
    return;
  }
  removing_ = false;
}

void WorkpieceManager::mark_initial() { initial_pools_ = pools_; }

size_t WorkpieceManager::reset() {
  const size_t n = pieces_.size();
  pieces_.clear();
  by_entity_.clear();
  active_.clear();
  pools_ = initial_pools_;
  next_id_ = 1;
  return n;
}

void WorkpieceManager::set_state(Workpiece& w, State s) {
  w.state = s;
  if (s == State::Frozen)
    active_.erase(w.id);
  else
    active_.insert(w.id);
}

const WorkpieceManager::Workpiece* WorkpieceManager::get(std::uint32_t id) const {
  auto f = pieces_.find(id);
  return f == pieces_.end() ? nullptr : &f->second;
}

std::uint32_t WorkpieceManager::of_entity(EntityId e) const {
  auto f = by_entity_.find(e);
  return f == by_entity_.end() ? 0 : f->second;
}

std::vector<std::uint32_t> WorkpieceManager::ids() const {
  std::vector<std::uint32_t> v;
  for (const auto& [id, w] : pieces_) v.push_back(id);
  return v;
}

size_t WorkpieceManager::count(State s) const {
  size_t n = 0;
  for (const auto& [id, w] : pieces_) n += w.state == s;
  return n;
}

size_t WorkpieceManager::bodies(const std::string& type) const {
  auto f = pools_.find(type);
  return f == pools_.end() ? 0 : f->second.all.size();
}

}  // namespace emu
