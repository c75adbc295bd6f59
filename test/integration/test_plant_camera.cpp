// The plant_camera plugin in a real world: pictures at the right frames, of the right size, and
// showing what stands where (colours, shadow, sky), checked pixel by pixel against a projection
// worked out here independently of the plugin.
#include <gtest/gtest.h>

#include <cmath>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "plant.hpp"

using namespace emu;
namespace fs = std::filesystem;

namespace {

// A grey floor, a red box at (1, 0) and a blue one at (-1.2, 0.5), both 0.5 m cubes on the
// floor; the sun from +x, a little -y, 45 degrees up, so the red box's shadow falls towards -x.
const std::string kCameraScene = R"(scene: {frame_rate: 100}
entities:
  - {name: floor, shapes: [{box: [10, 10, 0.1], pose: {xyz: [0, 0, -0.05]}}], tags: {color: grey}}
  - {name: red_box, pose: {xyz: [1, 0, 0.25]}, shapes: [{box: [0.5, 0.5, 0.5]}], tags: {color: red}}
  - {name: blue_box, pose: {xyz: [-1.2, 0.5, 0.25]}, shapes: [{box: [0.5, 0.5, 0.5]}], tags: {rgb: "0.1,0.2,0.9"}}
)";
const std::string kSun = "[1, -0.5, 1]";

struct Picture {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  Vec3 at(double col, double row) const {
    const int c = int(col), r = int(row);
    EXPECT_TRUE(c >= 0 && c < width && r >= 0 && r < height) << "pixel " << c << "," << r << " is outside";
    const unsigned char* p = &rgb[(size_t(std::clamp(r, 0, height - 1)) * width + std::clamp(c, 0, width - 1)) * 3];
    return Vec3(p[0], p[1], p[2]) / 255.0;
  }
};

// Pictures are rendered and written off the sim thread: a file appears (whole: written through
// a rename) a little after the frame it shows.
bool wait_for_file(const fs::path& file) {
  for (int i = 0; i < 1000 && !fs::exists(file); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return fs::exists(file);
}

Picture read_ppm(const fs::path& file) {
  Picture p;
  EXPECT_TRUE(wait_for_file(file)) << file << " never came";
  std::ifstream f(file, std::ios::binary);
  std::string magic;
  int maxval = 0;
  f >> magic >> p.width >> p.height >> maxval;
  f.get();  // the one whitespace byte before the pixels
  EXPECT_EQ(magic, "P6") << file;
  EXPECT_EQ(maxval, 255) << file;
  p.rgb.resize(size_t(p.width) * p.height * 3);
  f.read(reinterpret_cast<char*>(p.rgb.data()), std::streamsize(p.rgb.size()));
  EXPECT_EQ(size_t(f.gcount()), p.rgb.size()) << file << ": short";
  return p;
}

// Where a world point lands in a pinhole picture: worked out from eye, target, up and the
// vertical field of view, the way a textbook would, not with the plugin's code.
struct Pinhole {
  Vec3 eye, target, up = Vec3::UnitZ();
  double fov_deg;
  int width, height;
  Eigen::Vector2d project(const Vec3& p) const {
    const Vec3 f = (target - eye).normalized(), r = f.cross(up).normalized(), u = r.cross(f);
    const Vec3 d = p - eye;
    const double t = std::tan(fov_deg * M_PI / 360);
    const double x = d.dot(r) / d.dot(f) / t, y = d.dot(u) / d.dot(f) / t;  // -1..1 vertically
    return Eigen::Vector2d((x * height / width + 1) / 2 * width, (1 - y) / 2 * height);
  }
};

struct PictureDir {
  fs::path path;
  PictureDir() {
    static int n = 0;
    path = fs::temp_directory_path() / ("plant_camera_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::remove_all(path);
  }
  ~PictureDir() { fs::remove_all(path); }
  std::vector<std::string> files() const {
    std::vector<std::string> v;
    if (fs::exists(path))
      for (const auto& e : fs::directory_iterator(path))
        if (e.path().extension() == ".ppm") v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
  // The pictures once `n` are written (or what there is after 10 s).
  std::vector<std::string> files(size_t n) const {
    for (int i = 0; i < 1000 && files().size() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return files();
  }
};

std::string camera(const std::string& name, const std::string& params) {
  return "devices:\n  - {type: plant_camera, name: " + name + ", params: {" + params + "}}\n";
}

bool reddish(const Vec3& c) { return c.x() > 0.15 && c.x() > 2 * c.y() && c.x() > 2 * c.z(); }
bool bluish(const Vec3& c) { return c.z() > 0.15 && c.z() > 2 * c.x() && c.z() > 1.5 * c.y(); }
double brightness(const Vec3& c) { return c.sum() / 3; }

}  // namespace

TEST(PlantCamera, WritesPicturesAtTheFirstFrameAndEveryInterval) {
  PictureDir out;
  emu::testing::Plant plant(
      kCameraScene +
      camera("cam", "eye: [0, -6, 1.5], target: [0, 0, 0.25], width: 64, height: 40, interval: 0.5, out_dir: '" +
                        out.path.string() + "'"));
  plant.run(0.01);
  EXPECT_EQ(out.files(1), std::vector<std::string>({"cam_000001.ppm"}));
  plant.run(1.0);  // to frame 101
  EXPECT_EQ(out.files(3), std::vector<std::string>({"cam_000001.ppm", "cam_000050.ppm", "cam_000100.ppm"}));
  const Picture p = read_ppm(out.path / "cam_000050.ppm");
  EXPECT_EQ(p.width, 64);
  EXPECT_EQ(p.height, 40);
  auto names = plant.event_names("cam");
  names.erase(std::remove(names.begin(), names.end(), "configured"), names.end());  // the core's
  EXPECT_EQ(names, std::vector<std::string>({"picture", "picture", "picture"}));
}

TEST(PlantCamera, ThePerspectivePictureShowsTheBoxesTheirShadowAndTheSky) {
  PictureDir out;
  const Pinhole cam{Vec3(0, -6, 1.5), Vec3(0, 0, 0.25), Vec3::UnitZ(), 45, 320, 200};
  emu::testing::Plant plant(
      kCameraScene + camera("cam", "eye: [0, -6, 1.5], target: [0, 0, 0.25], width: 320, height: 200, sun: " + kSun +
                                       ", out_dir: '" + out.path.string() + "'"));
  plant.run(0.01);
  const Picture p = read_ppm(out.path / "cam_000001.ppm");
  ASSERT_EQ(p.width, 320);
  ASSERT_EQ(p.height, 200);
  const auto red = cam.project(Vec3(1, 0, 0.25)), blue = cam.project(Vec3(-1.2, 0.5, 0.25));
  EXPECT_TRUE(reddish(p.at(red.x(), red.y()))) << p.at(red.x(), red.y()).transpose();
  EXPECT_TRUE(bluish(p.at(blue.x(), blue.y()))) << p.at(blue.x(), blue.y()).transpose();
  // Floor at (0.6, 0.1): the sun's ray from it passes through the red box. At (0.6, -1): open.
  const auto shade = cam.project(Vec3(0.6, 0.1, 0)), open = cam.project(Vec3(0.6, -1, 0));
  const Vec3 in_shadow = p.at(shade.x(), shade.y()), in_sun = p.at(open.x(), open.y());
  EXPECT_LT(brightness(in_shadow), 0.7 * brightness(in_sun)) << in_shadow.transpose() << " vs " << in_sun.transpose();
  // The floor is grey: no channel far from the others.
  EXPECT_LT((in_sun.array() - in_sun.mean()).abs().maxCoeff(), 0.05) << in_sun.transpose();
  // The top row looks above the horizon: sky, bluer than it is red.
  const Vec3 sky = p.at(160, 2);
  EXPECT_GT(sky.z(), sky.x() + 0.05) << sky.transpose();
  EXPECT_GT(brightness(sky), 0.5) << sky.transpose();
}

TEST(PlantCamera, AnOrthographicTopViewSeesBothBoxesWhereTheyAre) {
  PictureDir out;
  // 6 m across 300 pixels: 50 px/m, the picture's centre at the world's origin, +y up (north).
  emu::testing::Plant plant(kCameraScene + camera("top",
                                                  "eye: [0, 0, 10], target: [0, 0, 0], projection: orthographic, "
                                                  "ortho_width: 6, width: 300, height: 200, out_dir: '" +
                                                      out.path.string() + "'"));
  plant.run(0.01);
  const Picture p = read_ppm(out.path / "top_000001.ppm");
  auto pixel = [&](double x, double y) { return p.at(150 + 50 * x, 100 - 50 * y); };
  EXPECT_TRUE(reddish(pixel(1, 0))) << pixel(1, 0).transpose();
  EXPECT_TRUE(bluish(pixel(-1.2, 0.5))) << pixel(-1.2, 0.5).transpose();
  // Mirrored or turned, a box would land on floor: check the places where they are not.
  EXPECT_FALSE(reddish(pixel(-1, 0)));
  EXPECT_FALSE(bluish(pixel(1.2, 0.5)));
  EXPECT_FALSE(bluish(pixel(-1.2, -0.5)));
  const Vec3 floor = pixel(0, -1.5);
  EXPECT_LT((floor.array() - floor.mean()).abs().maxCoeff(), 0.05) << floor.transpose();
}

TEST(PlantCamera, WorkpiecesComeOutInTheirTypesColour) {
  PictureDir out;
  emu::testing::Plant plant(kCameraScene + "include: [" EMULATOR_MODELS_DIR "/workpieces/types.yaml]\n" +
                            camera("top",
                                   "eye: [0, 0, 5], target: [0, 0, 0], projection: orthographic, ortho_width: 0.4, "
                                   "width: 100, height: 100, interval: 0.02, out_dir: '" +
                                       out.path.string() + "'"));
  // a bracket (blue) lying on the floor at the origin
  plant.workpieces().create("bracket", Pose(Vec3(0, 0, 0.0), Quat::Identity()), "test");
  plant.run(0.03);
  const Picture p = read_ppm(out.path / "top_000002.ppm");
  EXPECT_TRUE(bluish(p.at(50, 50))) << p.at(50, 50).transpose();
}

TEST(PlantCamera, APictureShowsTheFrameItWasTakenAtWhileTheWorldMovesOn) {
  PictureDir out;
  // a kinematic red box under a top view, moved away in the frames right after the first
  // picture was taken, while that picture is still being rendered on its own thread
  emu::testing::Plant plant(
      "scene: {frame_rate: 100}\nentities:\n"
      "  - {name: floor, shapes: [{box: [10, 10, 0.1], pose: {xyz: [0, 0, -0.05]}}], tags: {color: grey}}\n"
      "  - {name: mover, body: kinematic, pose: {xyz: [1, 0, 0.25]}, shapes: [{box: [0.5, 0.5, 0.5]}], tags: {color: "
      "red}}\n" +
      camera("top",
             "eye: [0, 0, 10], target: [0, 0, 0], projection: orthographic, ortho_width: 6, width: 600, height: 400, "
             "interval: 100, out_dir: '" +
                 out.path.string() + "'"));
  plant.run(0.01);
  const EntityId mover = plant.world().id_of("mover");
  for (int i = 0; i < 20; ++i) {
    plant.world().set_world_pose(mover, Pose(Vec3(-1 - 0.05 * i, 1, 0.25), Quat::Identity()));
    plant.run(0.01);
  }
  const Picture p = read_ppm(out.path / "top_000001.ppm");
  auto pixel = [&](double x, double y) { return p.at(300 + 100 * x, 200 - 100 * y); };
  EXPECT_TRUE(reddish(pixel(1, 0))) << pixel(1, 0).transpose();
  EXPECT_FALSE(reddish(pixel(-1.5, 1))) << pixel(-1.5, 1).transpose();
  EXPECT_FALSE(reddish(pixel(-1, 1))) << pixel(-1, 1).transpose();
}

TEST(PlantCamera, RenderingLeavesTheWorldAsItWas) {
  PictureDir out;
  emu::testing::Plant plant(
      kCameraScene +
      camera("cam", "eye: [0, -6, 1.5], target: [0, 0, 0.25], width: 32, height: 20, interval: 0.01, out_dir: '" +
                        out.path.string() + "'"));
  const size_t entities = plant.world().entity_count();
  const std::uint64_t version = plant.world().structure_version();
  plant.run(0.05);
  EXPECT_EQ(out.files(5).size(), 5u);
  EXPECT_EQ(plant.world().entity_count(), entities);
  EXPECT_EQ(plant.world().structure_version(), version);
  EXPECT_EQ(plant.at("red_box"), Vec3(1, 0, 0.25));
}

namespace {
void expect_config_error(const std::string& params, const std::string& expected) {
  PictureDir out;
  try {
    emu::testing::Plant plant(kCameraScene + camera("cam_bad", params + ", out_dir: '" + out.path.string() + "'"));
    ADD_FAILURE() << "no error for " << params;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("device 'cam_bad'"), std::string::npos) << what;
    EXPECT_NE(what.find(expected), std::string::npos) << what;
  }
}
}  // namespace

TEST(PlantCamera, BadParametersAreConfigErrorsNamingDeviceAndKey) {
  expect_config_error("eye: [0, -6, 1.5], target: [0, 0, 0], width: 0", "parameter 'width'");
  expect_config_error("eye: [0, -6, 1.5], target: [0, 0, 0], height: -3", "parameter 'height'");
  expect_config_error("eye: [1, 2, 3], target: [1, 2, 3]", "parameter 'target'");
  expect_config_error("eye: [0, -6, 1.5], target: [0, 0, 0], projection: fisheye", "parameter 'projection'");
  expect_config_error("eye: [0, -6, 1.5], target: [0, 0, 0], fov_deg: 180", "parameter 'fov_deg'");
  expect_config_error("eye: [0, -6, 1.5], target: [0, 0, 0], interval: 0", "parameter 'interval'");
  expect_config_error("eye: [0, 0, 5], target: [0, 0, 0], projection: orthographic, ortho_width: 0",
                      "parameter 'ortho_width'");
}

TEST(PlantCamera, WithoutOutDirThePicturesGoIntoTheRunsOutputFolder) {
  emu::testing::Plant plant(
      kCameraScene + camera("cam", "eye: [0, -6, 1.5], target: [0, 0, 0.25], width: 16, height: 10, interval: 1"));
  plant.emu->step();
  const auto dir = std::filesystem::path(plant.emu->options().out_dir) / "pictures";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  EXPECT_TRUE(wait_for_file(dir / "cam_000001.ppm"));
}
