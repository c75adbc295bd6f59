#include "camera.hpp"

#include <cmath>
#include <stdexcept>

namespace plant_camera {

Camera::Camera(const CameraSpec& s) : spec_(s) {
  if (s.width < 1 || s.height < 1)
    throw std::invalid_argument(s.width < 1 ? "width: must be at least 1" : "height: must be at least 1");
  if (!s.eye.allFinite() || !s.target.allFinite()) throw std::invalid_argument("eye: eye and target must be finite");
  const Vec3 view = s.target - s.eye;
  if (!(view.norm() > 1e-9))
    throw std::invalid_argument("target: must differ from eye (the camera looks from eye to target)");
  forward_ = view.normalized();
  // The first of up, +y, +x that is not along the view direction.
  Vec3 up_hint = s.up;
  for (const Vec3& candidate : {s.up, Vec3(Vec3::UnitY()), Vec3(Vec3::UnitX())}) {
    up_hint = candidate;
    if (candidate.norm() > 1e-12 && forward_.cross(candidate.normalized()).norm() > 1e-6) break;
  }
  right_ = forward_.cross(up_hint).normalized();
  up_ = right_.cross(forward_);
  const double aspect = double(s.width) / double(s.height);
  if (s.orthographic) {
    if (!(s.ortho_width > 0) || !std::isfinite(s.ortho_width))
      throw std::invalid_argument("ortho_width: must be positive");
    half_w_ = s.ortho_width / 2;
    half_h_ = half_w_ / aspect;
  } else {
    if (!(s.fov_deg > 0 && s.fov_deg < 180)) throw std::invalid_argument("fov_deg: must be between 0 and 180 degrees");
    half_h_ = std::tan(s.fov_deg * M_PI / 360);
    half_w_ = half_h_ * aspect;
  }
}

void Camera::ray(double px, double py, Vec3& origin, Vec3& direction) const {
  // -1..1 across the picture, +1 at the right and at the top
  const double x = 2 * px / spec_.width - 1;
  const double y = 1 - 2 * py / spec_.height;
  if (spec_.orthographic) {
    origin = spec_.eye + right_ * (x * half_w_) + up_ * (y * half_h_);
    direction = forward_;
  } else {
    origin = spec_.eye;
    direction = (forward_ + right_ * (x * half_w_) + up_ * (y * half_h_)).normalized();
  }
}

}  // namespace plant_camera
