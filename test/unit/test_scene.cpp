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
  static int& counter() { static int c = 0; return c; }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

// Returns the error message of loading `text`, or "" if it loaded.
std::string error_of(const std::string& text, std::string* path_out = nullptr) {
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
)");
  Scene s = load_scene(p);
  ASSERT_EQ(s.entities.size(), 2u);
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
  EXPECT_EQ(error_of("entities:\n  - name: a\n    colour: red\n"),
            "scene.yaml:3: entity: unknown key 'colour' (allowed: body, contact_events, friction, mass, name, parent, "
            "pose, restitution, rolling_friction, sensor, shapes, tags)");
  EXPECT_EQ(error_of("scene:\n  frame_rate: -5\n"), "scene.yaml:2: scene.frame_rate: must be positive");
  EXPECT_EQ(error_of("entities:\n  - name: a\n  - name: a\n"), "scene.yaml:3: duplicate entity name 'a'");
  EXPECT_EQ(error_of("entities:\n  - name: a\n    body: floating\n"),
            "scene.yaml:3: entity 'a': body must be static, kinematic or dynamic, not 'floating'");
  EXPECT_EQ(error_of("entities:\n  - name: a\n    parent: b\n"),
            "scene.yaml:3: entity 'a': parent 'b' is not an entity declared before it");
  EXPECT_EQ(error_of("entities:\n  - name: a\n    shapes:\n      - box: [1, 0, 1]\n"), "scene.yaml:4: box: sizes must be positive");
  EXPECT_EQ(error_of("entities:\n  - name: a\n    pose: {xyz: [1, .nan, 0]}\n"), "scene.yaml:3: pose.xyz: must be finite");
  EXPECT_EQ(error_of("devices:\n  - type: presence_sensor\n"), "scene.yaml:2: device without a name");
  EXPECT_EQ(error_of("devices:\n  - {type: x, name: 'bad name'}\n"),
            "scene.yaml:2: device name 'bad name' is not a valid ROS name (letters, digits, _ and /, starting with a letter)");
  EXPECT_EQ(error_of("entities:\n  - name: a\n    body: dynamic\n"), "scene.yaml:2: entity 'a': a dynamic body needs at least one shape");
}

TEST(SceneErrors, YamlSyntaxMissingMeshMissingInclude) {
  std::string m = error_of("entities:\n  - name: a\n    shapes: [box: [1, 2\n");
  EXPECT_NE(m.find("scene.yaml:"), std::string::npos) << m;
  EXPECT_NE(m.find("YAML syntax error"), std::string::npos) << m;
  m = error_of("entities:\n  - name: a\n    shapes:\n      - mesh: {file: nowhere.stl}\n");
  EXPECT_EQ(m.rfind("scene.yaml:4: mesh: ", 0), 0u) << m;
  EXPECT_NE(m.find("nowhere.stl: cannot open mesh file"), std::string::npos) << m;
  m = error_of("include: [other.yaml]\n");
  EXPECT_EQ(m.rfind("scene.yaml:1: included file not found: ", 0), 0u) << m;
  EXPECT_EQ(error_of("include: [scene.yaml]\n").rfind("scene.yaml:1: include cycle", 0), 0u);
}

TEST(SceneErrors, MissingFile) {
  try {
    load_scene("/nonexistent/scene.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scene.yaml: scene file not found");
  }
}
