// STL (binary and ASCII) and OBJ readers: enough of both formats for CAD exports.
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "emulator/shape.hpp"

namespace emu {
namespace {

std::runtime_error mesh_error(const std::string& path, int line, const std::string& what) {
  return std::runtime_error(path + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

void add_vertex(TriMesh& m, float x, float y, float z, double scale) {
  m.vertices.push_back(static_cast<float>(x * scale));
  m.vertices.push_back(static_cast<float>(y * scale));
  m.vertices.push_back(static_cast<float>(z * scale));
}

void load_stl(const std::string& path, const std::string& data, double scale, TriMesh& m) {
  // A binary STL has an 80-byte header and a count that predicts the size exactly; ASCII files
  // that start with "solid" but have a matching size are rare enough to trust the size check.
  if (data.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + std::size_t(n) * 50) {
      for (std::uint32_t t = 0; t < n; ++t) {
        const char* rec = data.data() + 84 + std::size_t(t) * 50 + 12;
        for (int v = 0; v < 3; ++v) {
          float xyz[3];
          std::memcpy(xyz, rec + 12 * v, 12);
          add_vertex(m, xyz[0], xyz[1], xyz[2], scale);
          m.indices.push_back(static_cast<unsigned>(m.indices.size()));
        }
      }
      return;
    }
  }
  if (data.compare(0, 5, "solid") != 0) throw mesh_error(path, 0, "not an STL file (neither binary nor ASCII)");
  std::istringstream in(data);
  std::string line;
  int lineno = 0, in_facet = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "vertex") {
      float x, y, z;
      if (!(ls >> x >> y >> z)) throw mesh_error(path, lineno, "bad vertex line");
      add_vertex(m, x, y, z, scale);
      m.indices.push_back(static_cast<unsigned>(m.indices.size()));
      ++in_facet;
    } else if (word == "endloop") {
      if (in_facet != 3) throw mesh_error(path, lineno, "a facet needs exactly 3 vertices");
      in_facet = 0;
    }
  }
}

void load_obj(const std::string& path, const std::string& data, double scale, TriMesh& m) {
  std::istringstream in(data);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "v") {
      float x, y, z;
      if (!(ls >> x >> y >> z)) throw mesh_error(path, lineno, "bad vertex line");
      add_vertex(m, x, y, z, scale);
    } else if (word == "f") {
      std::vector<long> face;
      std::string tok;
      while (ls >> tok) {
        long idx = std::strtol(tok.c_str(), nullptr, 10);  // "7/1/3" reads as 7
        long nv = static_cast<long>(m.vertex_count());
        if (idx < 0) idx = nv + idx + 1;  // negative indices count from the end
        if (idx < 1 || idx > nv) throw mesh_error(path, lineno, "face index " + tok + " out of range");
        face.push_back(idx - 1);
      }
      if (face.size() < 3) throw mesh_error(path, lineno, "a face needs at least 3 vertices");
      for (size_t i = 1; i + 1 < face.size(); ++i) {
        m.indices.push_back(unsigned(face[0]));
        m.indices.push_back(unsigned(face[i]));
        m.indices.push_back(unsigned(face[i + 1]));
      }
    }
  }
}

}  // namespace

std::shared_ptr<TriMesh> load_mesh(const std::string& path, double scale) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw mesh_error(path, 0, "cannot open mesh file");
  std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto m = std::make_shared<TriMesh>();
  m->source = path;
  std::string ext = path.size() > 4 ? path.substr(path.size() - 4) : "";
  for (auto& c : ext) c = static_cast<char>(std::tolower(c));
  if (ext == ".stl")
    load_stl(path, data, scale, *m);
  else if (ext == ".obj")
    load_obj(path, data, scale, *m);
  else
    throw mesh_error(path, 0, "unknown mesh format (use .stl or .obj)");
  if (m->triangle_count() == 0) throw mesh_error(path, 0, "mesh has no triangles");
  return m;
}

void TriMesh::bounds(Vec3& lo, Vec3& hi) const {
  lo = Vec3::Constant(1e300);
  hi = Vec3::Constant(-1e300);
  for (size_t i = 0; i < vertex_count(); ++i) {
    lo = lo.cwiseMin(vertex(i));
    hi = hi.cwiseMax(vertex(i));
  }
}

}  // namespace emu
