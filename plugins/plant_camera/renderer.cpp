#include "renderer.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

namespace plant_camera {

namespace {

// Light haze at the horizon to blue overhead: rays that hit nothing.
Rgb sky(const Vec3& dir) {
  const double t = std::clamp(dir.z(), 0.0, 1.0);
  const Rgb horizon(0.86, 0.9, 0.95), zenith(0.36, 0.56, 0.88);
  return horizon + (zenith - horizon) * std::sqrt(t);
}

std::uint8_t to_byte(double v) { return std::uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255)); }

}  // namespace

Image render(const emu::RayView& rays, const std::unordered_map<emu::EntityId, Rgb>& colors, const Camera& camera,
             const Lighting& light) {
  const CameraSpec& spec = camera.spec();
  const int ss = std::max(1, light.supersample);
  Image img(spec.width, spec.height);
  // Bands of rows keep the ray buffers small whatever the picture size.
  const int rays_per_row = spec.width * ss * ss;
  const int band = std::max(1, 65536 / rays_per_row);
  std::vector<Vec3> origins, dirs, shadow_origins, shadow_dirs;
  std::vector<Rgb> lit;           // per view ray: its colour once the shadow is known
  std::vector<double> sun_share;  // per view ray: the direct light it gets if not in shadow
  std::vector<int> shadow_of;     // per shadow ray: its view ray
  const Vec3 to_sun = light.sun.normalized();
  for (int row0 = 0; row0 < spec.height; row0 += band) {
    const int rows = std::min(band, spec.height - row0);
    origins.clear();
    dirs.clear();
    for (int r = row0; r < row0 + rows; ++r)
      for (int c = 0; c < spec.width; ++c)
        for (int sy = 0; sy < ss; ++sy)
          for (int sx = 0; sx < ss; ++sx) {
            Vec3 o, d;
            camera.ray(c + (sx + 0.5) / ss, r + (sy + 0.5) / ss, o, d);
            origins.push_back(o);
            dirs.push_back(d);
          }
    const auto hits = rays.raycast_batch(origins, dirs, light.max_distance);
    lit.assign(hits.size(), Rgb::Zero());
    sun_share.assign(hits.size(), 0.0);
    shadow_origins.clear();
    shadow_dirs.clear();
    shadow_of.clear();
    for (size_t i = 0; i < hits.size(); ++i) {
      if (!hits[i]) {
        lit[i] = sky(dirs[i]);
        continue;
      }
      const emu::RayHit& h = *hits[i];
      auto known = colors.find(h.entity);
      const Rgb base = known != colors.end() ? known->second : kLightGrey;
      // Sky light comes mostly from above: tops a little brighter than walls, walls than undersides.
      const double ambient = light.ambient * (0.8 + 0.2 * h.normal.z());
      const double direct = (1 - light.ambient) * std::max(0.0, h.normal.dot(to_sun));
      lit[i] = base * ambient;
      if (direct > 0) {
        sun_share[i] = direct;
        // Off the surface a little (more far away, where float precision is coarser), so the
        // shadow ray does not hit the face it starts on.
        shadow_origins.push_back(h.point + h.normal * (5e-4 + 1e-4 * h.distance));
        shadow_dirs.push_back(to_sun);
        shadow_of.push_back(int(i));
        lit[i] = base;  // scaled below, once the shadow is known
      }
    }
    const auto blocked = rays.raycast_batch(shadow_origins, shadow_dirs, light.max_distance);
    for (size_t k = 0; k < blocked.size(); ++k) {
      const int i = shadow_of[k];
      const double ambient = light.ambient * (0.8 + 0.2 * hits[i]->normal.z());
      lit[i] = lit[i] * (ambient + (blocked[k] ? 0.0 : sun_share[i]));
    }
    // Average the samples of each pixel.
    size_t i = 0;
    for (int r = row0; r < row0 + rows; ++r)
      for (int c = 0; c < spec.width; ++c) {
        Rgb sum = Rgb::Zero();
        for (int s = 0; s < ss * ss; ++s) sum += lit[i++];
        sum /= double(ss * ss);
        std::uint8_t* px = &img.rgb[(size_t(r) * spec.width + c) * 3];
        for (int k = 0; k < 3; ++k) px[k] = to_byte(sum[k]);
      }
  }
  return img;
}

}  // namespace plant_camera
