#include "number_text.hpp"
#include "emulator/scene.hpp"

#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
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

// Every number of a scene is finite and within the plausible range of what it is.
double get_double(const YAML::Node& n, const SourceLoc& at, const std::string& what, double lo = -kDefaultParamBound,
                  double hi = kDefaultParamBound) {
  double v;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(loc_of(n, at.file), what + ": expected a number");
  if (!std::isfinite(v)) fail(loc_of(n, at.file), what + ": must be finite");
  if (v < lo || v > hi)
    fail(loc_of(n, at.file), what + ": must be in [" + num(lo) + ", " + num(hi) + "], not " + num(v));
  return v;
}

double get_positive(const YAML::Node& n, const SourceLoc& at, const std::string& what, double hi = kDefaultParamBound) {
  const double v = get_double(n, at, what, -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  if (v <= 0) fail(loc_of(n, at.file), what + ": must be positive, not " + num(v));
  if (v > hi) fail(loc_of(n, at.file), what + ": must be at most " + num(hi) + ", not " + num(v));
  return v;
}

// A size: a box side, a radius, a length.
double get_size(const YAML::Node& n, const SourceLoc& at, const std::string& what) {
  return get_double(n, at, what, SceneLimits::min_size, SceneLimits::max_size);
}

// A whole number in [lo, hi] (written as an integer or a float with no fraction).
long get_whole(const YAML::Node& n, const SourceLoc& at, const std::string& what, long lo, long hi) {
  // its own range, not the default bound of numbers (a seed may be larger)
  const double v = get_double(n, at, what, -std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  if (v != std::floor(v) || v < double(lo) || v > double(hi))
    fail(loc_of(n, at.file),
         what + ": expected a whole number " + std::to_string(lo) + ".." + std::to_string(hi) + ", not " + num(v));
  return long(v);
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

// Entity and device names become ROS names and tf frames: '/' separates levels, as in the names
// devices give what they make (robot_a/base_link, trolley_3/carrier/hook_1).
constexpr size_t kMaxNameLength = 128;
std::string get_name(const YAML::Node& n, const SourceLoc& at, const std::string& what) {
  static const std::regex ok("[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)*");
  std::string s = get_string(n, at, what);
  if (s.size() > kMaxNameLength)
    fail(loc_of(n, at.file),
         what + " of " + std::to_string(s.size()) + " characters: at most " + std::to_string(kMaxNameLength));
  if (!std::regex_match(s, ok))
    fail(loc_of(n, at.file), what + " '" + s +
                                 "' is not a valid ROS name (letters, digits and _, each level starting with a letter, "
                                 "levels separated by /)");
  return s;
}

std::map<std::string, std::string> get_tags(const YAML::Node& n, const SourceLoc& at) {
  std::map<std::string, std::string> tags;
  if (!n.IsMap()) fail(loc_of(n, at.file), "tags must be a map of key: value");
  for (const auto& kv : n) tags[kv.first.Scalar()] = kv.second.IsScalar() ? kv.second.Scalar() : "";
  return tags;
}

// friction, restitution and rolling_friction of an entity or a workpiece type.
void get_material(const YAML::Node& n, const SourceLoc& at, const std::string& what, Material& m) {
  if (n["friction"]) m.friction = get_double(n["friction"], at, what + ": friction", 0, SceneLimits::max_friction);
  if (n["restitution"]) m.restitution = get_double(n["restitution"], at, what + ": restitution", 0, 1);
  if (n["rolling_friction"])
    m.rolling_friction =
        get_double(n["rolling_friction"], at, what + ": rolling_friction (m)", 0, SceneLimits::max_rolling_friction);
}

struct Loader {
  Scene scene;
  std::set<std::string> entity_names, device_names, region_names;
  // Whether a device's parent is there. In a scene file: an entity declared before it; for
  // devices added to a running emulator, an entity of its world.
  std::function<bool(const std::string&)> entity_exists = [this](const std::string& n) {
    return entity_names.count(n) > 0;
  };
  std::string parent_rule = "is not an entity declared before it";
  std::set<std::string> open_files;  // include cycle detection

  void load(const std::string& path, bool top, const SourceLoc& included_from) {
    fs::path abs;
    bool exists = false;
    try {
      abs = fs::weakly_canonical(fs::absolute(path));
      exists = fs::is_regular_file(abs);
    } catch (const fs::filesystem_error& e) {  // a name too long, a loop of links...
      if (top) throw ConfigError(path + ": " + e.code().message());
      fail(included_from, "cannot include '" + path.substr(0, 200) + "': " + e.code().message());
    }
    const std::string file = abs.string();
    if (!exists) {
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
    reject_duplicate_keys(root, file);
    if (root.IsNull()) {
      scene.warnings.push_back(file + ": the file is empty");
      open_files.erase(file);
      return;
    }
    check_keys(root, at, "scene file",
               {"scene", "include", "python_paths", "entities", "regions", "devices", "workpiece_types", "faults"});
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
      for (const auto& p : pp)
        scene.python_paths.push_back((fs::path(dir) / get_string(p, at, "python_paths")).string());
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
    if (auto fs = root["faults"]) {
      if (!fs.IsSequence()) fail(loc_of(fs, file), "faults must be a list");
      for (const auto& f : fs) fault(f, file);
    }
    open_files.erase(file);
  }

  void settings(const YAML::Node& n, const std::string& file) {
    SourceLoc at = loc_of(n, file);
    check_keys(n, at, "scene",
               {"name", "frame_rate", "substeps", "gravity", "tf_rate", "clock_rate", "diagnostics_rate", "seed", "erp",
                "cfm", "max_contacts", "solver_iterations", "auto_disable", "static_extent", "settle_speed",
                "settle_spin", "settle_time", "freeze_workpieces", "max_bodies"});
    auto& s = scene.settings;
    if (n["name"]) s.name = get_string(n["name"], at, "scene.name");
    if (n["frame_rate"]) s.frame_rate = get_positive(n["frame_rate"], at, "scene.frame_rate", 10000);
    if (n["substeps"]) s.substeps = int(get_whole(n["substeps"], at, "scene.substeps", 1, 1000));
    if (n["gravity"]) s.physics.gravity = parse_vec3(n["gravity"], at, "scene.gravity", -1000, 1000);
    if (n["tf_rate"]) s.tf_rate = get_double(n["tf_rate"], at, "scene.tf_rate (0: every frame)", 0, 10000);
    if (n["clock_rate"]) s.clock_rate = get_double(n["clock_rate"], at, "scene.clock_rate (0: every frame)", 0, 10000);
    if (n["diagnostics_rate"])
      s.diagnostics_rate = get_positive(n["diagnostics_rate"], at, "scene.diagnostics_rate", 1000);
    if (n["seed"]) s.seed = static_cast<unsigned long>(get_whole(n["seed"], at, "scene.seed", 0, (1L << 53)));
    if (n["erp"]) s.physics.erp = get_positive(n["erp"], at, "scene.erp", 1);
    if (n["cfm"]) s.physics.cfm = get_positive(n["cfm"], at, "scene.cfm", 1);
    if (n["max_contacts"]) s.physics.max_contacts = int(get_whole(n["max_contacts"], at, "scene.max_contacts", 1, 64));
    if (n["solver_iterations"])
      s.physics.solver_iterations = int(get_whole(n["solver_iterations"], at, "scene.solver_iterations", 1, 1000));
    if (n["auto_disable"]) s.physics.auto_disable = get_bool(n["auto_disable"], at, "scene.auto_disable");
    if (n["static_extent"])
      s.physics.static_extent = get_positive(n["static_extent"], at, "scene.static_extent", SceneLimits::coordinate);
    if (n["settle_speed"]) s.workpieces.settle_speed = get_positive(n["settle_speed"], at, "scene.settle_speed", 100);
    if (n["settle_spin"]) s.workpieces.settle_spin = get_positive(n["settle_spin"], at, "scene.settle_spin", 1000);
    if (n["settle_time"]) s.workpieces.settle_time = get_positive(n["settle_time"], at, "scene.settle_time", 3600);
    if (n["freeze_workpieces"]) s.workpieces.freeze = get_bool(n["freeze_workpieces"], at, "scene.freeze_workpieces");
    if (n["max_bodies"]) s.workpieces.max_bodies = int(get_whole(n["max_bodies"], at, "scene.max_bodies", 1, 1000000));
    s.physics.physics_dt = 1.0 / (s.frame_rate * s.substeps);
  }

  void fault(const YAML::Node& n, const std::string& file) {
    SourceLoc at = loc_of(n, file);
    check_keys(n, at, "fault", {"at", "device", "fault", "duration", "params", "mtbf", "mttr"});
    FaultPlan f;
    f.where = at;
    if (!n["device"] || !n["fault"]) fail(at, "a fault needs a device and a fault (its name)");
    f.device = get_string(n["device"], at, "fault.device");
    f.fault = get_string(n["fault"], at, "fault.fault");
    const bool scheduled = bool(n["at"]), random = n["mtbf"] || n["mttr"];
    if (scheduled == random)
      fail(at, "fault '" + f.fault + "' of '" + f.device +
                   "': give either at (and duration) for a scheduled fault, or mtbf and mttr for a random one");
    constexpr double kLongest = 1e7;  // s: about 116 days of sim time
    if (scheduled) {
      f.at = get_double(n["at"], at, "fault.at (s of run time)", 0, kLongest);
      if (n["duration"])
        f.duration = get_double(n["duration"], at, "fault.duration (s, 0: until cleared)", 0, kLongest);
    } else {
      if (!n["mtbf"] || !n["mttr"]) fail(at, "a random fault needs both mtbf and mttr (s)");
      if (n["duration"]) fail(loc_of(n["duration"], file), "a random fault lasts mttr on average: no duration");
      f.mtbf = get_positive(n["mtbf"], at, "fault.mtbf (s)", kLongest);
      f.mttr = get_positive(n["mttr"], at, "fault.mttr (s)", kLongest);
    }
    if (n["params"]) {
      if (!n["params"].IsMap()) fail(loc_of(n["params"], file), "fault.params must be a map");
      f.params = n["params"];
    }
    scene.faults.push_back(f);
  }

  void entity(const YAML::Node& n, const std::string& file, const std::string& dir) {
    SourceLoc at = loc_of(n, file);
    EntitySpec e = parse_entity(n, at, dir);
    if (!entity_names.insert(e.name).second) fail(loc_of(n["name"], file), "duplicate entity name '" + e.name + "'");
    if (!e.parent.empty() && !entity_names.count(e.parent))
      fail(loc_of(n["parent"], file),
           "entity '" + e.name + "': parent '" + e.parent + "' is not an entity declared before it");
    scene.entities.push_back(e);
    scene.entity_where.push_back(at);
  }

  void workpiece_type(const YAML::Node& n, const std::string& file, const std::string& dir) {
    SourceLoc at = loc_of(n, file);
    check_keys(
        n, at, "workpiece type",
        {"name", "mass", "friction", "restitution", "rolling_friction", "color", "pool", "settle", "skin", "body"});
    if (!n["name"]) fail(at, "workpiece type without a name");
    WorkpieceType t;
    t.name = get_name(n["name"], at, "workpiece type name");
    for (const auto& o : scene.workpiece_types)
      if (o.name == t.name) fail(loc_of(n["name"], file), "duplicate workpiece type '" + t.name + "'");
    const std::string what = "workpiece type '" + t.name + "'";
    if (n["mass"])
      t.mass = get_double(n["mass"], at, what + ": mass (kg)", SceneLimits::min_mass, SceneLimits::max_mass);
    get_material(n, at, what, t.material);
    if (n["color"]) t.color = get_string(n["color"], at, what + ": color");
    if (n["pool"]) t.pool = int(get_whole(n["pool"], at, what + ": pool", 0, 1000000));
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
      if (s.kind == Shape::Kind::Mesh)
        fail(at, what + ": body shapes must be convex primitives; give the mesh as skin");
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
    if (n["size"]) {
      r.size = parse_vec3(n["size"], at, "region '" + r.name + "': size", 0, 2 * SceneLimits::coordinate);
      if ((r.size.array() <= 0).any())
        fail(loc_of(n["size"], file), "region '" + r.name + "': size: each side must be positive");
    }
    if (n["tags"]) r.tags = get_tags(n["tags"], at);
    scene.regions.push_back(r);
  }

  void device(const YAML::Node& n, const std::string& file) {
    SourceLoc at = loc_of(n, file);
    check_keys(n, at, "device", {"type", "name", "parent", "pose", "rate", "phase", "params"});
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
      if (!entity_exists(d.parent))
        fail(loc_of(n["parent"], file), what + ": parent '" + d.parent + "' " + parent_rule);
    }
    if (n["pose"]) d.pose = parse_pose(n["pose"], loc_of(n["pose"], file));
    if (n["rate"]) d.rate = get_positive(n["rate"], at, what + ": rate (Hz)", 10000);
    if (n["phase"]) {
      const SourceLoc pat = loc_of(n["phase"], file);
      if (d.rate <= 0) fail(pat, what + ": phase (s) offsets the calls of a device with a rate; give it a rate");
      d.phase = parse_number(n["phase"], pat, what + ": phase (s)", 0, 1.0 / d.rate);
      if (d.phase >= 1.0 / d.rate)
        fail(pat, what + ": phase (s) must be below one period of its rate (" + std::to_string(1.0 / d.rate) + " s)");
    }
    if (n["params"]) d.params = n["params"];
    scene.devices.push_back(d);
  }
};

}  // namespace

double parse_number(const YAML::Node& n, const SourceLoc& where, const std::string& what, double lo, double hi) {
  return get_double(n, where, what, lo, hi);
}

long parse_whole(const YAML::Node& n, const SourceLoc& where, const std::string& what, long lo, long hi) {
  return get_whole(n, where, what, lo, hi);
}

Vec3 parse_vec3(const YAML::Node& n, const SourceLoc& where, const std::string& what, double lo, double hi) {
  if (!n.IsSequence() || n.size() != 3) fail(loc_of(n, where.file), what + ": expected [x, y, z]");
  return Vec3(get_double(n[0], where, what, lo, hi), get_double(n[1], where, what, lo, hi),
              get_double(n[2], where, what, lo, hi));
}

Vec3 parse_vec3(const YAML::Node& n, const SourceLoc& where, const std::string& what) {
  return parse_vec3(n, where, what, -kDefaultParamBound, kDefaultParamBound);
}

void reject_duplicate_keys(const YAML::Node& n, const std::string& file) {
  if (n.IsSequence()) {
    for (const auto& e : n) reject_duplicate_keys(e, file);
    return;
  }
  if (!n.IsMap()) return;
  std::map<std::string, YAML::Node> seen;
  for (const auto& kv : n) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (kv.first.IsScalar()) {
      auto [it, fresh] = seen.emplace(k, kv.first);
      if (!fresh)
        fail(loc_of(kv.first, file), "duplicate key '" + k + "' (first at line " +
                                         std::to_string(loc_of(it->second, file).line) +
                                         "): YAML would keep only one of them");
    } else if (!kv.first.IsNull()) {
      fail(loc_of(kv.first, file), "a key must be a plain name, not a list or a map");
    }
    reject_duplicate_keys(kv.second, file);
  }
}

Pose parse_pose(const YAML::Node& n, const SourceLoc& where) {
  if (n.IsSequence())
    return Pose(parse_vec3(n, where, "pose (m)", -SceneLimits::coordinate, SceneLimits::coordinate), Quat::Identity());
  check_keys(n, where, "pose", {"xyz", "rpy", "quat"});
  Vec3 xyz = n["xyz"] ? parse_vec3(n["xyz"], where, "pose.xyz (m)", -SceneLimits::coordinate, SceneLimits::coordinate)
                      : Vec3::Zero();
  if (n["rpy"] && n["quat"]) fail(where, "pose: give rpy or quat, not both");
  if (n["quat"]) {
    const YAML::Node q = n["quat"];
    if (!q.IsSequence() || q.size() != 4) fail(loc_of(q, where.file), "pose.quat: expected [x, y, z, w]");
    const std::string what = "pose.quat (x, y, z, w)";
    Quat quat(get_double(q[3], where, what), get_double(q[0], where, what), get_double(q[1], where, what),
              get_double(q[2], where, what));
    const double norm = quat.norm();
    if (!std::isfinite(norm) || norm < 1e-9)
      fail(loc_of(q, where.file), "pose.quat: cannot be normalized (norm " + num(norm) + ")");
    return Pose(xyz, Quat(quat.coeffs() / norm));
  }
  Vec3 rpy =
      n["rpy"] ? parse_vec3(n["rpy"], where, "pose.rpy (rad)", -SceneLimits::angle, SceneLimits::angle) : Vec3::Zero();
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
    r = get_size(v["radius"], at, kind + ".radius (m)");
    // a capsule of length 0 is a sphere; a cylinder needs a length
    l = get_double(v["length"], at, kind + ".length (m)", kind == "capsule" ? 0 : SceneLimits::min_size,
                   SceneLimits::max_size);
  };
  if (kind == "box") {
    return Shape::box(parse_vec3(v, at, "box sides (m)", SceneLimits::min_size, SceneLimits::max_size), off);
  }
  if (kind == "sphere") {
    if (v.IsMap()) check_keys(v, at, "sphere", {"radius"});
    if (v.IsMap() && !v["radius"]) fail(at, "sphere: needs radius");
    double r = get_size(v.IsMap() ? v["radius"] : v, at, "sphere radius (m)");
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
  double scale = v["scale"] ? get_double(v["scale"], at, "mesh.scale", 1e-6, 1e6) : 1.0;
  std::string path = fs::path(file).is_absolute() ? file : (fs::path(base_dir) / file).string();
  try {
    return Shape::from_mesh(load_mesh(path, scale), off);
  } catch (const std::exception& e) {
    fail(loc_of(v["file"], where.file), std::string("mesh: ") + e.what());
  }
}

EntitySpec parse_entity(const YAML::Node& n, const SourceLoc& at, const std::string& dir) {
  const std::string& file = at.file;
  check_keys(n, at, "entity",
             {"name", "parent", "pose", "body", "shapes", "mass", "friction", "restitution", "rolling_friction",
              "sensor", "contact_events", "collision_group", "tags"});
  if (!n["name"]) fail(at, "entity without a name");
  EntitySpec e;
  e.name = get_name(n["name"], at, "entity name");
  const std::string what = "entity '" + e.name + "'";
  if (n["parent"]) e.parent = get_string(n["parent"], at, what + ": parent");
  if (n["pose"]) e.pose = parse_pose(n["pose"], loc_of(n["pose"], file));
  if (n["body"]) {
    std::string b = get_string(n["body"], at, what + ": body");
    if (!parse_body_type(b, e.body))
      fail(loc_of(n["body"], file), what + ": body must be static, kinematic or dynamic, not '" + b + "'");
  }
  if (n["mass"]) e.mass = get_double(n["mass"], at, what + ": mass (kg)", SceneLimits::min_mass, SceneLimits::max_mass);
  get_material(n, at, what, e.material);
  if (n["sensor"]) e.sensor = get_bool(n["sensor"], at, what + ": sensor");
  if (n["contact_events"]) e.contact_events = get_bool(n["contact_events"], at, what + ": contact_events");
  if (n["collision_group"]) e.collision_group = get_name(n["collision_group"], at, what + ": collision_group");
  if (n["tags"]) e.tags = get_tags(n["tags"], at);
  if (auto sh = n["shapes"]) {
    if (!sh.IsSequence()) fail(loc_of(sh, file), what + ": shapes must be a list");
    for (const auto& s : sh) e.shapes.push_back(parse_shape(s, loc_of(s, file), dir));
  }
  if (e.body == BodyType::Dynamic && e.shapes.empty()) fail(at, what + ": a dynamic body needs at least one shape");
  if (e.sensor && e.body == BodyType::Dynamic) fail(at, what + ": a sensor cannot be a dynamic body");
  return e;
}

std::vector<DeviceSpec> parse_devices(const std::string& yaml_text, const std::string& origin,
                                      const std::function<bool(const std::string&)>& entity_exists) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(origin + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  reject_duplicate_keys(root, origin);
  YAML::Node list;  // a fresh node: assigning to one that is in the document would alter the document
  if (root.IsMap() && root["devices"] && root.size() == 1)
    list = root["devices"];
  else if (root.IsMap())  // one entry
    list.push_back(root);
  else
    list = root;
  if (!list.IsSequence() || list.size() == 0)
    throw ConfigError(origin + ":1: expected a device entry or a list of them ({type, name, ...})");
  Loader l;
  l.entity_exists = entity_exists;
  l.parent_rule = "is not an entity of the running world";
  for (const auto& d : list) l.device(d, origin);
  return std::move(l.scene.devices);
}

Scene load_scene(const std::string& path, const std::vector<std::string>& fault_plans) {
  Loader l;
  l.load(path, true, SourceLoc{path, 0});
  for (const auto& plan : fault_plans) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(plan);
    } catch (const YAML::BadFile&) {
      throw ConfigError(plan + ": cannot read the fault plan");
    } catch (const YAML::ParserException& e) {
      throw ConfigError(plan + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
    }
    if (root.IsMap()) check_keys(root, SourceLoc{plan, 1}, "fault plan (it holds only faults:)", {"faults"});
    l.load(plan, false, SourceLoc{plan, 0});
  }
  if (l.scene.entities.empty() && l.scene.devices.empty())
    l.scene.warnings.push_back(l.scene.files.front() +
                               ": the scene has no entities and no devices: nothing will happen");
  return std::move(l.scene);
}

}  // namespace emu
