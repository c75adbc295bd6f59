// Collision and visual shapes of entities. A compound is simply several shapes on one entity.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "emulator/pose.hpp"

namespace emu {

// A triangle mesh in its own frame (metres), shared between entities that use the same file.
struct TriMesh {
  std::string source;             // file it came from, for messages
  std::vector<float> vertices;    // x,y,z per vertex
  std::vector<unsigned> indices;  // three per triangle
  size_t triangle_count() const { return indices.size() / 3; }
  size_t vertex_count() const { return vertices.size() / 3; }
  Vec3 vertex(size_t i) const { return Vec3(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]); }
  void bounds(Vec3& lo, Vec3& hi) const;
};

// Reads binary or ASCII STL and Wavefront OBJ (v/f lines; polygons are fanned into triangles).
// Throws std::runtime_error naming the file and, for text formats, the line.
std::shared_ptr<TriMesh> load_mesh(const std::string& path, double scale = 1.0);

struct Shape {
  enum class Kind { Box, Sphere, Cylinder, Capsule, Mesh };
  Kind kind = Kind::Box;
  Vec3 size = Vec3(1, 1, 1);  // Box: full extents
  double radius = 0.5;        // Sphere, Cylinder, Capsule
  double length = 1.0;        // Cylinder, Capsule: along local z (capsule: without the caps)
  std::shared_ptr<TriMesh> mesh;
  Pose offset;  // relative to the entity frame

  static Shape box(const Vec3& size, const Pose& offset = Pose());
  static Shape sphere(double r, const Pose& offset = Pose());
  static Shape cylinder(double r, double len, const Pose& offset = Pose());
  static Shape capsule(double r, double len, const Pose& offset = Pose());
  static Shape from_mesh(std::shared_ptr<TriMesh> m, const Pose& offset = Pose());

  double volume() const;
  // The radius of a sphere about the entity origin that holds the shape (its offset included).
  double bounding_radius() const;
  const char* kind_name() const;
};

// Triangles of a shape in the entity frame (offset applied): used by the ray mirror and renderers.
void tessellate(const Shape& s, std::vector<float>& vertices, std::vector<unsigned>& indices, int segments = 24);

}  // namespace emu
