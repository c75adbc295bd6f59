#include "emulator/scene.hpp"

#include <cmath>
#include <filesystem>
#include <regex>
#include <set>

namespace fs = std::filesystem;

namespace emu {

SourceLoc loc_of(const YAML::Node& n, const std::string& file) {
  SourceLoc l;
  l.file = file;
  if (n) {
    const YAML::Mark m = n.Mark();
    if (m.line >= 0) l.line = m.line + 1;
  }
  return l;
}

namespace {

[[noreturn]] void fail(const SourceLoc& at, const std::string& msg) { throw ConfigError(at.str() + ": " + msg); }

void check_keys(const YAML::Node& map, const SourceLoc& at, const std::string& what,
                const std::set<std::string>& allowed) {
  if (!map.IsMap()) fail(at, what + " must be a map");
  for (const auto& kv : map) {
    const std::string k = kv.first.Scalar();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(loc_of(kv.first, at.file), what + ": unknown key '" + k + "' (allowed: " + list + ")");
    }
  }
}

double get_double(const YAML::Node& n, const SourceLoc& at, const std::string& what) {
  double v;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(loc_of(n, at.file), what + ": expected a number");
  if (!std::isfinite(v)) fail(loc_of(n, at.file), what + ": must be finite");
  return v;
}

double get_positive(const YAML::Node& n, const SourceLoc& at, const std::string& what) {
  double v = get_double(n, at, what);
  if (v <= 0) fail(loc_of(n, at.file), what + ": must be positive");
  return v;
}

bool get_bool(const YAML::Node& n, const SourceLoc& at, const std::string& what) {
  bool v;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(loc_of(n, at.file), what + ": expected true or false");
  return v;
}

std::string get_string(const YAML::Node& n, const SourceLoc& at, const std::string& what) {
  if (!n.IsScalar()) fail(loc_of(n, at.file), what + ": expected a string");
  return n.Scalar();
}

// Entity and device names become ROS names and tf frames.
std::string get_name(const YAML::Node& n, const SourceLoc& at, const std::string& what) {
  static const std::regex ok("[A-Za-z][A-Za-z0-9_]*(/[A-Za-z0-9_]+)*");
  std::string s = get_string(n, at, what);
  if (!std::regex_match(s, ok))
    fail(loc_of(n, at.file), what + " '" + s + "' is not a valid ROS name (letters, digits, _ and /, starting with a letter)");
  return s;
}

std::map<std::string, std::string> get_tags(const YAML::Node& n, const SourceLoc& at) {
  std::map<std::string, std::string> tags;
  if (!n.IsMap()) fail(loc_of(n, at.file), "tags must be a map of key: value");
  for (const auto& kv : n) tags[kv.first.Scalar()] = kv.second.IsScalar() ? kv.second.Scalar() : "";
  return tags;
}

struct Loader {
  Scene scene;
  std::set<std::string> entity_names, device_names, region_names;
  std::set<std::string> open_files;  // include cycle detection

  void load(const std::string& path, bool top, const SourceLoc& included_from) {
    fs::path abs = fs::weakly_canonical(fs::absolute(path));
    const std::string file = abs.string();
    if (!fs::exists(abs)) {
      if (top) throw ConfigError(file + ": scene file not found");
      fail(included_from, "included file not found: " + file);
    }
    if (open_files.count(file)) fail(included_from, "include cycle through " + file);
    open_files.insert(file);
    scene.files.push_back(file);
    YAML::Node root;
    try {
      root = YAML::LoadFile(file);
    } catch (const YAML::ParserException& e) {
      throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    }
    SourceLoc at{file, 1};
    if (root.IsNull()) { open_files.erase(file); return; }
    check_keys(root, at, "scene file", {"scene", "include", "python_paths", "entities", "regions", "devices", "workpiece_types"});
    const std::string dir = abs.parent_path().string();
    if (root["scene"]) {
      if (!top) fail(loc_of(root["scene"], file), "scene settings belong in the top scene file, not in an include");
      settings(root["scene"], file);
    }
    if (auto inc = root["include"]) {
      if (!inc.IsSequence()) fail(loc_of(inc, file), "include must be a list of files");
      for (const auto& f : inc) {
        std::string rel = get_string(f, at, "include");
        load((fs::path(dir) / rel).string(), false, loc_of(f, file));
      }
    }
    if (auto pp = root["python_paths"]) {
      if (!pp.IsSequence()) fail(loc_of(pp, file), "python_paths must be a list of directories");
      for (const auto& p : pp) scene.python_paths.push_back((fs::path(dir) / get_string(p, at, "python_paths")).string());
    }
    if (auto es = root["entities"]) {
      if (!es.IsSequence()) fail(loc_of(es, file), "entities must be a list");
      for (const auto& e : es) entity(e, file, dir);
    }
    if (auto ws = root["workpiece_types"]) {
      if (!ws.IsSequence()) fail(loc_of(ws, file), "workpiece_types must be a list");
      for (const auto& w : ws) workpiece_type(w, file, dir);
    }
    if (auto rs = root["regions"]) {
      if (!rs.IsSequence()) fail(loc_of(rs, file), "regions must be a list");
      for (const auto& r : rs) region(r, file);
    }
    if (auto ds = root["devices"]) {
      if (!ds.IsSequence()) fail(loc_of(ds, file), "devices must be a list");
      for (const auto& d : ds) device(d, file);
    }
    open_files.erase(file);
  }

  void settings(const YAML::Node& n, const std::string& file) {
    SourceLoc at = loc_of(n, file);
    check_keys(n, at, "scene", {"name", "frame_rate", "substeps", "gravity", "tf_rate", "diagnostics_rate",
                                "seed", "erp", "cfm", "max_contacts", "solver_iterations", "auto_disable", "static_extent",
                                "settle_speed", "settle_spin", "settle_time", "freeze_workpieces", "max_bodies"});
    auto& s = scene.settings;
    if (n["name"]) s.name = get_string(n["name"], at, "scene.name");
    if (n["frame_rate"]) s.frame_rate = get_positive(n["frame_rate"], at, "scene.frame_rate");
    if (n["substeps"]) {
      double v = get_positive(n["substeps"], at, "scene.substeps");
      if (v != std::floor(v) || v > 1000) fail(loc_of(n["substeps"], file), "scene.substeps: expected a whole number 1..1000");
      s.substeps = int(v);
    }
    if (n["gravity"]) s.physics.gravity = parse_vec3(n["gravity"], at, "scene.gravity");
    if (n["tf_rate"]) s.tf_rate = get_double(n["tf_rate"], at, "scene.tf_rate");
    if (n["diagnostics_rate"]) s.diagnostics_rate = get_positive(n["diagnostics_rate"], at, "scene.diagnostics_rate");
    if (n["seed"]) s.seed = static_cast<unsigned long>(get_double(n["seed"], at, "scene.seed"));
    if (n["erp"]) s.physics.erp = get_positive(n["erp"], at, "scene.erp");
    if (n["cfm"]) s.physics.cfm = get_positive(n["cfm"], at, "scene.cfm");
    if (n["max_contacts"]) s.physics.max_contacts = int(get_positive(n["max_contacts"], at, "scene.max_contacts"));
    if (n["solver_iterations"]) s.physics.solver_iterations = int(get_positive(n["solver_iterations"], at, "scene.solver_iterations"));
    if (n["auto_disable"]) s.physics.auto_disable = get_bool(n["auto_disable"], at, "scene.auto_disable");
    if (n["static_extent"]) s.physics.static_extent = get_positive(n["static_extent"], at, "scene.static_extent");
    if (n["settle_speed"]) s.workpieces.settle_speed = get_positive(n["settle_speed"], at, "scene.settle_speed");
    if (n["settle_spin"]) s.workpieces.settle_spin = get_positive(n["settle_spin"], at, "scene.settle_spin");
    if (n["settle_time"]) s.workpieces.settle_time = get_positive(n["settle_time"], at, "scene.settle_time");
    if (n["freeze_workpieces"]) s.workpieces.freeze = get_bool(n["freeze_workpieces"], at, "scene.freeze_workpieces");
    if (n["max_bodies"]) s.workpieces.max_bodies = int(get_positive(n["max_bodies"], at, "scene.max_bodies"));
    if (s.tf_rate < 0) fail(loc_of(n["tf_rate"], file), "scene.tf_rate: must be 0 (every frame) or positive");
    s.physics.physics_dt = 1.0 / (s.frame_rate * s.substeps);
  }

  void entity(const YAML::Node& n, const std::string& file, const std::string& dir) {
    SourceLoc at = loc_of(n, file);
    EntitySpec e = parse_entity(n, at, dir);
    if (!entity_names.insert(e.name).second) fail(loc_of(n["name"], file), "duplicate entity name '" + e.name + "'");
    if (!e.parent.empty() && !entity_names.count(e.parent))
      fail(loc_of(n["parent"], file), "entity '" + e.name + "': parent '" + e.parent + "' is not an entity declared before it");
    scene.entities.push_back(e);
    scene.entity_where.push_back(at);
  }

  void workpiece_type(const YAML::Node& n, const std::string& file, const std::string& dir) {
    SourceLoc at = loc_of(n, file);
    check_keys(n, at, "workpiece type", {"name", "mass", "friction", "restitution", "rolling_friction", "color", "pool", "settle", "skin", "body"});
    if (!n["name"]) fail(at, "workpiece type without a name");
    WorkpieceType t;
    t.name = get_name(n["name"], at, "workpiece type name");
    for (const auto& o : scene.workpiece_types)
      if (o.name == t.name) fail(loc_of(n["name"], file), "duplicate workpiece type '" + t.name + "'");
    const std::string what = "workpiece type '" + t.name + "'";
    if (n["mass"]) t.mass = get_positive(n["mass"], at, what + ": mass");
    if (n["friction"]) t.material.friction = get_double(n["friction"], at, what + ": friction");
    if (n["restitution"]) t.material.restitution = get_double(n["restitution"], at, what + ": restitution");
    if (n["rolling_friction"]) t.material.rolling_friction = get_double(n["rolling_friction"], at, what + ": rolling_friction");
    if (n["color"]) t.color = get_string(n["color"], at, what + ": color");
    if (n["pool"]) t.pool = int(get_double(n["pool"], at, what + ": pool"));
    if (n["settle"]) t.settle = get_bool(n["settle"], at, what + ": settle");
    auto shapes = [&](const char* key, std::vector<Shape>& out) {
      const YAML::Node sh = n[key];
      if (!sh) return;
      if (!sh.IsSequence()) fail(loc_of(sh, file), what + ": " + key + " must be a list of shapes");
      for (const auto& s : sh) out.push_back(parse_shape(s, loc_of(s, file), dir));
    };
    shapes("body", t.body);
    shapes("skin", t.skin);
    if (t.body.empty()) fail(at, what + ": needs body: a list of convex shapes (box, sphere, cylinder, capsule)");
    for (const auto& s : t.body)
      if (s.kind == Shape::Kind::Mesh) fail(at, what + ": body shapes must be convex primitives; give the mesh as skin");
    if (t.pool < 0) fail(at, what + ": pool must be >= 0");
    scene.workpiece_types.push_back(t);
    scene.workpiece_where.push_back(at);
  }

  void region(const YAML::Node& n, const std::string& file) {
    SourceLoc at = loc_of(n, file);
    check_keys(n, at, "region", {"name", "pose", "size", "tags"});
    if (!n["name"]) fail(at, "region without a name");
    Region r;
    r.name = get_name(n["name"], at, "region name");
    if (!region_names.insert(r.name).second) fail(loc_of(n["name"], file), "duplicate region name '" + r.name + "'");
    if (n["pose"]) r.pose = parse_pose(n["pose"], loc_of(n["pose"], file));
    if (n["size"]) r.size = parse_vec3(n["size"], at, "region '" + r.name + "': size");
    if (n["tags"]) r.tags = get_tags(n["tags"], at);
    scene.regions.push_back(r);
  }

  void device(const YAML::Node& n, const std::string& file) {
    SourceLoc at = loc_of(n, file);
    check_keys(n, at, "device", {"type", "name", "parent", "pose", "rate", "params"});
    if (!n["type"]) fail(at, "device without a type");
    if (!n["name"]) fail(at, "device without a name");
    DeviceSpec d;
    d.where = at;
    d.type = get_string(n["type"], at, "device type");
    d.name = get_name(n["name"], at, "device name");
    if (!device_names.insert(d.name).second) fail(loc_of(n["name"], file), "duplicate device name '" + d.name + "'");
    const std::string what = "device '" + d.name + "'";
    if (n["parent"]) {
      d.parent = get_string(n["parent"], at, what + ": parent");
      if (!entity_names.count(d.parent))
        fail(loc_of(n["parent"], file), what + ": parent '" + d.parent + "' is not an entity declared before it");
    }
    if (n["pose"]) d.pose = parse_pose(n["pose"], loc_of(n["pose"], file));
    if (n["rate"]) d.rate = get_positive(n["rate"], at, what + ": rate");
    if (n["params"]) d.params = n["params"];
    scene.devices.push_back(d);
  }
};

}  // namespace

Vec3 parse_vec3(const YAML::Node& n, const SourceLoc& where, const std::string& what) {
  if (!n.IsSequence() || n.size() != 3) fail(loc_of(n, where.file), what + ": expected [x, y, z]");
  return Vec3(get_double(n[0], where, what), get_double(n[1], where, what), get_double(n[2], where, what));
}

Pose parse_pose(const YAML::Node& n, const SourceLoc& where) {
  if (n.IsSequence()) return Pose(parse_vec3(n, where, "pose"), Quat::Identity());
  check_keys(n, where, "pose", {"xyz", "rpy", "quat"});
  Vec3 xyz = n["xyz"] ? parse_vec3(n["xyz"], where, "pose.xyz") : Vec3::Zero();
  if (n["rpy"] && n["quat"]) fail(where, "pose: give rpy or quat, not both");
  if (n["quat"]) {
    const YAML::Node q = n["quat"];
    if (!q.IsSequence() || q.size() != 4) fail(loc_of(q, where.file), "pose.quat: expected [x, y, z, w]");
    Quat quat(get_double(q[3], where, "quat"), get_double(q[0], where, "quat"), get_double(q[1], where, "quat"),
              get_double(q[2], where, "quat"));
    if (quat.norm() < 1e-9) fail(loc_of(q, where.file), "pose.quat: zero quaternion");
    return Pose(xyz, quat.normalized());
  }
  Vec3 rpy = n["rpy"] ? parse_vec3(n["rpy"], where, "pose.rpy") : Vec3::Zero();
  return Pose::from_xyz_rpy(xyz, rpy);
}

Shape parse_shape(const YAML::Node& n, const SourceLoc& where, const std::string& base_dir) {
  if (!n.IsMap()) fail(where, "shape must be a map such as {box: [x, y, z]}");
  std::string kind;
  for (const auto& kv : n) {
    std::string k = kv.first.Scalar();
    if (k == "pose") continue;
    if (k != "box" && k != "sphere" && k != "cylinder" && k != "capsule" && k != "mesh")
      fail(loc_of(kv.first, where.file), "shape: unknown key '" + k + "' (box, sphere, cylinder, capsule, mesh, pose)");
    if (!kind.empty()) fail(loc_of(kv.first, where.file), "shape: one kind per entry (" + kind + " and " + k + ")");
    kind = k;
  }
  if (kind.empty()) fail(where, "shape: no kind given (box, sphere, cylinder, capsule, mesh)");
  Pose off = n["pose"] ? parse_pose(n["pose"], loc_of(n["pose"], where.file)) : Pose();
  const YAML::Node v = n[kind];
  SourceLoc at = loc_of(v, where.file);
  auto radius_length = [&](double& r, double& l) {
    check_keys(v, at, kind, {"radius", "length"});
    if (!v["radius"] || !v["length"]) fail(at, kind + ": needs radius and length");
    r = get_positive(v["radius"], at, kind + ".radius");
    l = get_positive(v["length"], at, kind + ".length");
  };
  if (kind == "box") {
    Vec3 s = parse_vec3(v, at, "box");
    if ((s.array() <= 0).any()) fail(at, "box: sizes must be positive");
    return Shape::box(s, off);
  }
  if (kind == "sphere") {
    double r = v.IsMap() ? (check_keys(v, at, "sphere", {"radius"}), get_positive(v["radius"], at, "sphere.radius"))
                         : get_positive(v, at, "sphere radius");
    return Shape::sphere(r, off);
  }
  if (kind == "cylinder" || kind == "capsule") {
    double r, l;
    radius_length(r, l);
    return kind == "cylinder" ? Shape::cylinder(r, l, off) : Shape::capsule(r, l, off);
  }
  check_keys(v, at, "mesh", {"file", "scale"});
  if (!v["file"]) fail(at, "mesh: needs file");
  std::string file = get_string(v["file"], at, "mesh.file");
  double scale = v["scale"] ? get_positive(v["scale"], at, "mesh.scale") : 1.0;
  std::string path = fs::path(file).is_absolute() ? file : (fs::path(base_dir) / file).string();
  try {
    return Shape::from_mesh(load_mesh(path, scale), off);
  } catch (const std::exception& e) {
    fail(loc_of(v["file"], where.file), std::string("mesh: ") + e.what());
  }
}

EntitySpec parse_entity(const YAML::Node& n, const SourceLoc& at, const std::string& dir) {
  const std::string& file = at.file;
  check_keys(n, at, "entity", {"name", "parent", "pose", "body", "shapes", "mass", "friction", "restitution",
                               "rolling_friction", "sensor", "contact_events", "tags"});
  if (!n["name"]) fail(at, "entity without a name");
  EntitySpec e;
  e.name = get_name(n["name"], at, "entity name");
  const std::string what = "entity '" + e.name + "'";
  if (n["parent"]) e.parent = get_string(n["parent"], at, what + ": parent");
  if (n["pose"]) e.pose = parse_pose(n["pose"], loc_of(n["pose"], file));
  if (n["body"]) {
    std::string b = get_string(n["body"], at, what + ": body");
    if (!parse_body_type(b, e.body)) fail(loc_of(n["body"], file), what + ": body must be static, kinematic or dynamic, not '" + b + "'");
  }
  if (n["mass"]) e.mass = get_positive(n["mass"], at, what + ": mass");
  if (n["friction"]) e.material.friction = get_double(n["friction"], at, what + ": friction");
  if (n["restitution"]) e.material.restitution = get_double(n["restitution"], at, what + ": restitution");
  if (n["rolling_friction"]) e.material.rolling_friction = get_double(n["rolling_friction"], at, what + ": rolling_friction");
  if (e.material.friction < 0 || e.material.restitution < 0 || e.material.restitution > 1 || e.material.rolling_friction < 0)
    fail(at, what + ": friction and rolling_friction must be >= 0, restitution in [0, 1]");
  if (n["sensor"]) e.sensor = get_bool(n["sensor"], at, what + ": sensor");
  if (n["contact_events"]) e.contact_events = get_bool(n["contact_events"], at, what + ": contact_events");
  if (n["tags"]) e.tags = get_tags(n["tags"], at);
  if (auto sh = n["shapes"]) {
    if (!sh.IsSequence()) fail(loc_of(sh, file), what + ": shapes must be a list");
    for (const auto& s : sh) e.shapes.push_back(parse_shape(s, loc_of(s, file), dir));
  }
  if (e.body == BodyType::Dynamic && e.shapes.empty()) fail(at, what + ": a dynamic body needs at least one shape");
  if (e.sensor && e.body == BodyType::Dynamic) fail(at, what + ": a sensor cannot be a dynamic body");
  return e;
}

Scene load_scene(const std::string& path) {
  Loader l;
  l.load(path, true, SourceLoc{path, 0});
  return std::move(l.scene);
}

}  // namespace emu
