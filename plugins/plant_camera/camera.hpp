// Where the camera stands and how it sees: the ray through any point of the picture.
#pragma once
#include <string>

#include "emulator/pose.hpp"

namespace plant_camera {

using emu::Vec3;

struct CameraSpec {
  Vec3 eye = Vec3(0, -5, 2);
  Vec3 target = Vec3::Zero();
  Vec3 up = Vec3::UnitZ();
  bool orthographic = false;
  double fov_deg = 45;      // vertical, perspective
  double ortho_width = 10;  // m across the picture, orthographic
  int width = 800, height = 500;
};

class Camera {
 public:
  // Throws std::invalid_argument (with the offending key first: "eye: ...") for a camera that
  // cannot be built. An `up` along the view direction (a view straight down) is replaced by
  // the world's +y, then +x: a top view shows north up without the scene saying so.
  explicit Camera(const CameraSpec& spec);

  // The ray through picture point (px, py) in pixels from the top-left corner (pixel centres
  // are at +0.5). The direction is unit length.
  void ray(double px, double py, Vec3& origin, Vec3& direction) const;
  // Sky colours depend on where a ray points.
  const Vec3& forward() const { return forward_; }
  const CameraSpec& spec() const { return spec_; }

 private:
  CameraSpec spec_;
  Vec3 forward_, right_, up_;
  double half_w_, half_h_;  // perspective: tangents of the half angles; orthographic: metres
};

}  // namespace plant_camera
