// Scene files: what parses, and that every error names the file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "emulator/scene.hpp"

using namespace emu;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() / ("emu_scene_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

// Returns the error message of loading `text`, or "" if it loaded.
std::string scene_error_of(const std::string& text, std::string* path_out = nullptr) {
  TempDir t;
  std::string p = t.write("scene.yaml", text);
  if (path_out) *path_out = fs::weakly_canonical(p).string();
  try {
    load_scene(p);
  } catch (const ConfigError& e) {
    std::string m = e.what();
    // make the message independent of the temp dir
    auto pos = m.find(fs::weakly_canonical(p).string());
    if (pos != std::string::npos) m.replace(pos, fs::weakly_canonical(p).string().size(), "scene.yaml");
    return m;
  }
  return "";
}

}  // namespace

TEST(Scene, ExampleSceneLoads) {
  Scene s = load_scene(EMULATOR_MODELS_DIR "/example.yaml");
  EXPECT_EQ(s.settings.name, "example");
  EXPECT_DOUBLE_EQ(s.settings.frame_rate, 100);
  EXPECT_EQ(s.settings.substeps, 5);
  EXPECT_DOUBLE_EQ(s.settings.physics.physics_dt, 0.002);
  ASSERT_GE(s.entities.size(), 3u);
  EXPECT_EQ(s.entities[0].name, "floor");
  EXPECT_EQ(s.entities[0].body, BodyType::Static);
  ASSERT_EQ(s.devices.size(), 3u);
  EXPECT_EQ(s.devices[0].type, "presence_sensor");
  EXPECT_GT(s.devices[0].where.line, 0);
  ASSERT_EQ(s.regions.size(), 1u);
}

TEST(Scene, ShapesAndPoses) {
  TempDir t;
  std::string p = t.write("s.yaml", R"(
entities:
  - name: a
    body: dynamic
    mass: 2
    pose: {xyz: [1, 2, 3], rpy: [0, 0, 1.5707963267948966]}
    shapes:
      - box: [1, 2, 3]
      - sphere: 0.5
        pose: [0, 0, 1]
      - cylinder: {radius: 0.1, length: 2}
      - capsule: {radius: 0.2, length: 1}
  - name: b
    parent: a
    pose: {xyz: [0, 1, 0], quat: [0, 0, 0, 1]}
    collision_group: gripper/jaws
)");
  Scene s = load_scene(p);
  ASSERT_EQ(s.entities.size(), 2u);
  EXPECT_EQ(s.entities[0].collision_group, "");
  EXPECT_EQ(s.entities[1].collision_group, "gripper/jaws");
  const auto& a = s.entities[0];
  EXPECT_EQ(a.body, BodyType::Dynamic);
  EXPECT_DOUBLE_EQ(a.mass, 2);
  ASSERT_EQ(a.shapes.size(), 4u);
  EXPECT_EQ(a.shapes[1].kind, Shape::Kind::Sphere);
  EXPECT_DOUBLE_EQ(a.shapes[1].offset.p.z(), 1);
  EXPECT_EQ(a.shapes[3].kind, Shape::Kind::Capsule);
  EXPECT_NEAR((a.pose.q * Vec3::UnitX() - Vec3::UnitY()).norm(), 0, 1e-12);
  EXPECT_EQ(s.entities[1].parent, "a");
}

TEST(Scene, IncludesAreRelativeToTheIncludingFile) {
  TempDir t;
  fs::create_directories(t.dir / "cells");
  t.write("cells/cell.yaml", "entities:\n  - name: table\n    shapes: [{box: [1, 1, 1]}]\n");
  std::string p = t.write("top.yaml", "scene: {name: top}\ninclude: [cells/cell.yaml]\nentities:\n  - name: lamp\n");
  Scene s = load_scene(p);
  ASSERT_EQ(s.entities.size(), 2u);
  EXPECT_EQ(s.entities[0].name, "table");
  EXPECT_EQ(s.files.size(), 2u);
}

TEST(SceneErrors, NameFileAndLine) {
  EXPECT_EQ(
      scene_error_of("entities:\n  - name: a\n    colour: red\n"),
      "scene.yaml:3: entity: unknown key 'colour' (allowed: body, collision_group, contact_events, friction, mass, "
      "name, parent, "
      "pose, restitution, rolling_friction, sensor, shapes, tags)");
  EXPECT_EQ(scene_error_of("scene:\n  frame_rate: -5\n"), "scene.yaml:2: scene.frame_rate: must be positive, not -5");
  EXPECT_EQ(scene_error_of("entities:\n  - name: a\n  - name: a\n"), "scene.yaml:3: duplicate entity name 'a'");
  EXPECT_EQ(scene_error_of("entities:\n  - name: a\n    collision_group: 'arm 1'\n"),
            "scene.yaml:3: entity 'a': collision_group 'arm 1' is not a valid ROS name (letters, digits and _, each "
            "level starting with a letter, levels separated by /)");
  EXPECT_EQ(scene_error_of("entities:\n  - name: a\n    body: floating\n"),
            "scene.yaml:3: entity 'a': body must be static, kinematic or dynamic, not 'floating'");
  EXPECT_EQ(scene_error_of("entities:\n  - name: a\n    parent: b\n"),
            "scene.yaml:3: entity 'a': parent 'b' is not an entity declared before it");
  EXPECT_EQ(scene_error_of("entities:\n  - name: a\n    shapes:\n      - box: [1, 0, 1]\n"),
            "scene.yaml:4: box sides (m): must be in [1e-05, 10000], not 0");
  EXPECT_EQ(scene_error_of("entities:\n  - name: a\n    pose: {xyz: [1, .nan, 0]}\n"),
            "scene.yaml:3: pose.xyz (m): must be finite");
  EXPECT_EQ(scene_error_of("devices:\n  - type: presence_sensor\n"), "scene.yaml:2: device without a name");
  EXPECT_EQ(
      scene_error_of("devices:\n  - {type: x, name: 'bad name'}\n"),
      "scene.yaml:2: device name 'bad name' is not a valid ROS name (letters, digits and _, each level starting with a "
      "letter, levels separated by /)");
  EXPECT_EQ(scene_error_of("entities:\n  - name: a\n    body: dynamic\n"),
            "scene.yaml:2: entity 'a': a dynamic body needs at least one shape");
  EXPECT_EQ(scene_error_of("devices:\n  - type: x\n    name: d\n    phase: 0.01\n"),
            "scene.yaml:4: device 'd': phase (s) offsets the calls of a device with a rate; give it a rate");
  EXPECT_EQ(scene_error_of("devices:\n  - type: x\n    name: d\n    rate: 10\n    phase: 0.1\n"),
            "scene.yaml:5: device 'd': phase (s) must be below one period of its rate (0.100000 s)");
  EXPECT_EQ(scene_error_of("devices:\n  - type: x\n    name: d\n    rate: 10\n    phase: -0.01\n"),
            "scene.yaml:5: device 'd': phase (s): must be in [0, 0.1], not -0.01");
}

TEST(SceneErrors, YamlSyntaxMissingMeshMissingInclude) {
  std::string m = scene_error_of("entities:\n  - name: a\n    shapes: [box: [1, 2\n");
  EXPECT_NE(m.find("scene.yaml:"), std::string::npos) << m;
  EXPECT_NE(m.find("YAML syntax error"), std::string::npos) << m;
  m = scene_error_of("entities:\n  - name: a\n    shapes:\n      - mesh: {file: nowhere.stl}\n");
  EXPECT_EQ(m.rfind("scene.yaml:4: mesh: ", 0), 0u) << m;
  EXPECT_NE(m.find("nowhere.stl: cannot open mesh file"), std::string::npos) << m;
  m = scene_error_of("include: [other.yaml]\n");
  EXPECT_EQ(m.rfind("scene.yaml:1: included file not found: ", 0), 0u) << m;
  EXPECT_EQ(scene_error_of("include: [scene.yaml]\n").rfind("scene.yaml:1: include cycle", 0), 0u);
}

TEST(SceneErrors, MissingFile) {
  try {
    load_scene("/nonexistent/scene.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scene.yaml: scene file not found");
  }
}

// Issue 14, item 5: nonsense that used to load without a word.
TEST(SceneErrors, DuplicateKeysNameBothLines) {
  EXPECT_EQ(scene_error_of("scene:\n  frame_rate: 100\n  frame_rate: 7\n"),
            "scene.yaml:3: duplicate key 'frame_rate' (first at line 2): YAML would keep only one of them");
  EXPECT_EQ(scene_error_of("include: []\nentities: []\ninclude: [x.yaml]\n"),
            "scene.yaml:3: duplicate key 'include' (first at line 1): YAML would keep only one of them");
  // at any depth, device parameters included
  EXPECT_EQ(scene_error_of("devices:\n  - type: t\n    name: d\n    params:\n      a: 1\n      b: {c: 1, c: 2}\n"),
            "scene.yaml:6: duplicate key 'c' (first at line 6): YAML would keep only one of them");
}

TEST(SceneErrors, HugeAndDegenerateNumbersAreRefused) {
  struct Case {
    const char* text;
    const char* says;
  };
  const Case cases[] = {
      {"entities:\n  - {name: a, shapes: [{box: [1e308, 0.1, 0.1]}]}\n",
       "box sides (m): must be in [1e-05, 10000], not 1e+308"},
      {"entities:\n  - {name: a, shapes: [{sphere: -1e308}]}\n", "sphere radius (m): must be in"},
      {"entities:\n  - {name: a, shapes: [{cylinder: {radius: 0.1, length: 1e308}}]}\n",
       "cylinder.length (m): must be in"},
      {"entities:\n  - {name: a, pose: {xyz: [1e308, 0, 0]}}\n", "pose.xyz (m): must be in [-10000, 10000]"},
      {"entities:\n  - {name: a, pose: {xyz: [0, 0, 0], quat: [1e308, 0, 0, 1]}}\n",
       "pose.quat (x, y, z, w): must be in"},
      {"entities:\n  - {name: a, pose: {xyz: [0, 0, 0], rpy: [0, 0, 90]}}\n", "pose.rpy (rad): must be in"},
      {"entities:\n  - {name: a, body: dynamic, mass: 1e308, shapes: [{sphere: 0.1}]}\n",
       "mass (kg): must be in [1e-06, 1e+06]"},
      {"entities:\n  - {name: a, body: dynamic, mass: 1e-300, shapes: [{sphere: 0.1}]}\n", "mass (kg): must be in"},
      {"regions:\n  - {name: r, size: [-1, 1, 1]}\n", "size: must be in [0, 20000], not -1"},
      {"regions:\n  - {name: r, size: [0, 1, 1]}\n", "size: each side must be positive"},
      {"regions:\n  - {name: r, size: [1e308, 1, 1]}\n", "size: must be in [0, 20000]"},
      {"scene: {seed: 1e308}\n", "scene.seed: expected a whole number 0..9007199254740992, not 1e+308"},
      {"scene: {max_bodies: 1e308}\n", "scene.max_bodies: expected a whole number 1..1000000"},
      {"scene: {frame_rate: 1e308}\n", "scene.frame_rate: must be at most 10000"},
      {"entities:\n  - {name: a//b}\n", "entity name 'a//b' is not a valid ROS name"},
      {"scene: {frame_rate: 20000}\n", "scene.frame_rate: must be at most 10000"},
      {"scene: {max_bodies: 2.5}\n", "scene.max_bodies: expected a whole number 1..1000000"},
  };
  for (const auto& c : cases) {
    const std::string m = scene_error_of(c.text);
    EXPECT_NE(m.find(c.says), std::string::npos) << c.text << " -> " << m;
    EXPECT_EQ(m.rfind("scene.yaml:", 0), 0u) << m;  // names the file and line
  }
  EXPECT_NE(
      scene_error_of("entities:\n  - {name: " + std::string(10000, 'a') + "}\n").find("10000 characters: at most 128"),
      std::string::npos);
}

// Whole numbers keep their own range, not the default bound of numbers (1e9): a ten-digit seed
// had been refused.
TEST(SceneErrors, ALargeSeedIsASeed) {
  TempDir t;
  EXPECT_EQ(load_scene(t.write("scene.yaml", "scene: {seed: 3645640000}\n")).settings.seed, 3645640000ul);
}

TEST(SceneErrors, AnEmptySceneIsAWarning) {
  TempDir t;
  Scene s = load_scene(t.write("scene.yaml", "scene: {name: nothing}\n"));
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("no entities and no devices"), std::string::npos);
}
