#include "emulator/shape.hpp"

#include <cmath>

namespace emu {

Shape Shape::box(const Vec3& size, const Pose& offset) {
  Shape s;
  s.kind = Kind::Box;
  s.size = size;
  s.offset = offset;
  return s;
}
Shape Shape::sphere(double r, const Pose& offset) {
  Shape s;
  s.kind = Kind::Sphere;
  s.radius = r;
  s.offset = offset;
  return s;
}
Shape Shape::cylinder(double r, double len, const Pose& offset) {
  Shape s;
  s.kind = Kind::Cylinder;
  s.radius = r;
  s.length = len;
  s.offset = offset;
  return s;
}
Shape Shape::capsule(double r, double len, const Pose& offset) {
  Shape s;
  s.kind = Kind::Capsule;
  s.radius = r;
  s.length = len;
  s.offset = offset;
  return s;
}
Shape Shape::from_mesh(std::shared_ptr<TriMesh> m, const Pose& offset) {
  Shape s;
  s.kind = Kind::Mesh;
  s.mesh = std::move(m);
  s.offset = offset;
  return s;
}

const char* Shape::kind_name() const {
  switch (kind) {
    case Kind::Box:
      return "box";
    case Kind::Sphere:
      return "sphere";
    case Kind::Cylinder:
      return "cylinder";
    case Kind::Capsule:
      return "capsule";
    case Kind::Mesh:
      return "mesh";
  }
  return "?";
}

double Shape::volume() const {
  switch (kind) {
    case Kind::Box:
      return size.prod();
    case Kind::Sphere:
      return 4.0 / 3.0 * M_PI * radius * radius * radius;
    case Kind::Cylinder:
      return M_PI * radius * radius * length;
    case Kind::Capsule:
      return M_PI * radius * radius * (length + 4.0 / 3.0 * radius);
    case Kind::Mesh: {
      Vec3 lo, hi;
      mesh->bounds(lo, hi);
      return (hi - lo).prod();  // the bounding box: a mesh's mass is spread over its extent
    }
  }
  return 0;
}

double Shape::bounding_radius() const {
  double own = 0;  // about the shape's own origin
  switch (kind) {
    case Kind::Box:
      own = size.norm() / 2;
      break;
    case Kind::Sphere:
      own = radius;
      break;
    case Kind::Cylinder:
      own = std::hypot(radius, length / 2);
      break;
    case Kind::Capsule:
      own = radius + length / 2;
      break;
    case Kind::Mesh:
      for (size_t i = 0; i < mesh->vertex_count(); ++i) own = std::max(own, mesh->vertex(i).norm());
      break;
  }
  return offset.p.norm() + own;
}

namespace {

struct Builder {
  std::vector<float>& v;
  std::vector<unsigned>& idx;
  const Pose& off;
  unsigned base;
  Builder(std::vector<float>& v_, std::vector<unsigned>& i_, const Pose& o)
      : v(v_), idx(i_), off(o), base(static_cast<unsigned>(v_.size() / 3)) {}
  unsigned vert(const Vec3& local) {
    Vec3 w = off * local;
    v.push_back(float(w.x()));
    v.push_back(float(w.y()));
    v.push_back(float(w.z()));
    return static_cast<unsigned>(v.size() / 3 - 1);
  }
  void tri(unsigned a, unsigned b, unsigned c) {
    idx.push_back(a);
    idx.push_back(b);
    idx.push_back(c);
  }
};

// A surface of revolution around z: rings of (radius, z) from bottom to top, closed at the poles
// when the radius there is zero.
void lathe(Builder& b, const std::vector<std::pair<double, double>>& profile, int seg) {
  std::vector<std::vector<unsigned>> rings;
  for (auto& [r, z] : profile) {
    std::vector<unsigned> ring;
    for (int i = 0; i < seg; ++i) {
      double a = 2 * M_PI * i / seg;
      ring.push_back(b.vert(Vec3(r * std::cos(a), r * std::sin(a), z)));
    }
    rings.push_back(ring);
  }
  for (size_t k = 0; k + 1 < rings.size(); ++k)
    for (int i = 0; i < seg; ++i) {
      int j = (i + 1) % seg;
      b.tri(rings[k][i], rings[k][j], rings[k + 1][j]);
      b.tri(rings[k][i], rings[k + 1][j], rings[k + 1][i]);
    }
  // caps where the profile ends at a nonzero radius
  auto cap = [&](const std::vector<unsigned>& ring, double z, bool up) {
    unsigned c = b.vert(Vec3(0, 0, z));
    for (int i = 0; i < seg; ++i) {
      int j = (i + 1) % seg;
      if (up)
        b.tri(c, ring[i], ring[j]);
      else
        b.tri(c, ring[j], ring[i]);
    }
  };
  if (profile.front().first > 1e-9) cap(rings.front(), profile.front().second, false);
  if (profile.back().first > 1e-9) cap(rings.back(), profile.back().second, true);
}

}  // namespace

void tessellate(const Shape& s, std::vector<float>& vertices, std::vector<unsigned>& indices, int seg) {
  Builder b(vertices, indices, s.offset);
  switch (s.kind) {
    case Shape::Kind::Box: {
      Vec3 h = s.size / 2;
      unsigned c[8];
      for (int i = 0; i < 8; ++i)
        c[i] = b.vert(Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
      const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
      for (auto& t : f) b.tri(c[t[0]], c[t[1]], c[t[2]]);
      break;
    }
    case Shape::Kind::Sphere:
    case Shape::Kind::Capsule: {
      double half = s.kind == Shape::Kind::Capsule ? s.length / 2 : 0;
      std::vector<std::pair<double, double>> prof;
      int rings = seg / 2;
      for (int k = 0; k <= rings; ++k) {
        double a = -M_PI / 2 + M_PI * k / rings;
        double z = s.radius * std::sin(a) + (k <= rings / 2 ? -half : half);
        prof.emplace_back(s.radius * std::cos(a), z);
        if (half > 0 && k == rings / 2) prof.emplace_back(s.radius * std::cos(a), s.radius * std::sin(a) + half);
      }
      lathe(b, prof, seg);
      break;
    }
    case Shape::Kind::Cylinder:
      lathe(b, {{s.radius, -s.length / 2}, {s.radius, s.length / 2}}, seg);
      break;
    case Shape::Kind::Mesh: {
      const TriMesh& m = *s.mesh;
      unsigned first = static_cast<unsigned>(vertices.size() / 3);
      for (size_t i = 0; i < m.vertex_count(); ++i) b.vert(m.vertex(i));
      for (unsigned i : m.indices) indices.push_back(first + i);
      break;
    }
  }
}

}  // namespace emu
