// Mesh files: binary and ASCII STL, OBJ, and their errors.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "emulator/shape.hpp"

using namespace emu;
namespace fs = std::filesystem;

namespace {
fs::path tmp(const std::string& name) {
  return fs::temp_directory_path() / ("emu_mesh_" + std::to_string(::getpid()) + name);
}
}  // namespace

TEST(Mesh, BinaryStl) {
  fs::path p = tmp("b.stl");
  {
    std::ofstream f(p, std::ios::binary);
    char header[80] = {0};
    f.write(header, 80);
    std::uint32_t n = 1;
    f.write(reinterpret_cast<char*>(&n), 4);
    float tri[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
    f.write(reinterpret_cast<char*>(tri), sizeof tri);
    std::uint16_t attr = 0;
    f.write(reinterpret_cast<char*>(&attr), 2);
  }
  auto m = load_mesh(p.string(), 2.0);
  ASSERT_EQ(m->triangle_count(), 1u);
  EXPECT_EQ(m->vertex(1), Vec3(2, 0, 0));  // scaled
  fs::remove(p);
}

TEST(Mesh, AsciiStlAndObj) {
  fs::path s = tmp("a.stl"), o = tmp("q.obj");
  std::ofstream(s) << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 "
                      "0\nendloop\nendfacet\nendsolid t\n";
  std::ofstream(o) << "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1 2/2 3/3 4/4\n";
  EXPECT_EQ(load_mesh(s.string())->triangle_count(), 1u);
  auto q = load_mesh(o.string());
  EXPECT_EQ(q->triangle_count(), 2u);  // the quad is fanned
  Vec3 lo, hi;
  q->bounds(lo, hi);
  EXPECT_EQ(hi, Vec3(1, 1, 0));
  fs::remove(s);
  fs::remove(o);
}

TEST(Mesh, ErrorsNameFileAndLine) {
  fs::path o = tmp("bad.obj");
  std::ofstream(o) << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
  try {
    load_mesh(o.string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), o.string() + ":3: face index 7 out of range");
  }
  EXPECT_THROW(load_mesh("/nonexistent.stl"), std::runtime_error);
  EXPECT_THROW(load_mesh(o.string() + ".ply"), std::runtime_error);
  fs::remove(o);
}

TEST(Mesh, TessellatedShapesAreClosedAndSized) {
  for (const Shape& s :
       {Shape::box(Vec3(1, 2, 3)), Shape::sphere(0.5), Shape::cylinder(0.5, 2), Shape::capsule(0.5, 1)}) {
    std::vector<float> v;
    std::vector<unsigned> idx;
    tessellate(s, v, idx, 24);
    ASSERT_GT(idx.size(), 0u);
    ASSERT_EQ(idx.size() % 3, 0u);
    for (unsigned i : idx) ASSERT_LT(i, v.size() / 3);
    Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
    for (size_t i = 0; i < v.size() / 3; ++i) {
      Vec3 p(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    Vec3 expect = s.kind == Shape::Kind::Box        ? s.size
                  : s.kind == Shape::Kind::Sphere   ? Vec3(1, 1, 1)
                  : s.kind == Shape::Kind::Cylinder ? Vec3(1, 1, 2)
                                                    : Vec3(1, 1, 2);
    EXPECT_NEAR((hi - lo).z(), expect.z(), 1e-6) << s.kind_name();
    EXPECT_NEAR((hi - lo).x(), expect.x(), 1e-6) << s.kind_name();
  }
}
