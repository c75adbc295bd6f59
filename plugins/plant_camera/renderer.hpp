// A picture of the world through a camera, cast with the world's Embree mirror: flat colours
// from the entities' tags, sunlight with hard shadows, sky where nothing is hit. Read only.
#pragma once
#include "camera.hpp"
#include "image.hpp"

namespace emu {
class World;
}

namespace plant_camera {

struct Lighting {
  Vec3 sun = Vec3(-0.45, -0.3, 1).normalized();  // towards the sun, unit length
  double ambient = 0.35;      // share of light that reaches faces the sun does not
  double max_distance = 200;  // m, of view rays and shadow rays
  int supersample = 1;        // rays per pixel along each axis (1: no anti-aliasing)
};

Image render(const emu::World& world, const Camera& camera, const Lighting& light);

}  // namespace plant_camera
