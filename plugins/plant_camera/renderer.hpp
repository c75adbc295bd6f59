// A picture through a camera, cast against the world's geometry (the world itself, or a frozen
// copy of it on another thread): flat colours per entity, sunlight with hard shadows, sky where
// nothing is hit. Read only.
#pragma once
#include <unordered_map>

#include "camera.hpp"
#include "emulator/ray_view.hpp"
#include "image.hpp"
#include "palette.hpp"

namespace plant_camera {

struct Lighting {
  Vec3 sun = Vec3(-0.45, -0.3, 1).normalized();  // towards the sun, unit length
  double ambient = 0.35;                         // share of light that reaches faces the sun does not
  double max_distance = 200;                     // m, of view rays and shadow rays
  int supersample = 1;                           // rays per pixel along each axis (1: no anti-aliasing)
};

// Entities missing from `colors` are light grey.
Image render(const emu::RayView& rays, const std::unordered_map<emu::EntityId, Rgb>& colors, const Camera& camera,
             const Lighting& light);

}  // namespace plant_camera
