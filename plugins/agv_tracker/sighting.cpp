#include "sighting.hpp"

#include <cmath>

namespace agv_tracker {

bool Camera::sees(const emu::Vec3& world_point) const {
  const emu::Vec3 c = pose.inverse() * world_point;
  const double depth = -c.z();
  if (depth <= 0 || depth > range) return false;
  return std::abs(std::atan2(c.x(), depth)) <= fov_x / 2 && std::abs(std::atan2(c.y(), depth)) <= fov_y / 2;
}

Pose2 Calibration::apply(const Pose2& p, const emu::Vec3& nadir) const {
  const double c = std::cos(dyaw), s = std::sin(dyaw);
  const double rx = p.x - nadir.x(), ry = p.y - nadir.y();
  return {nadir.x() + c * rx - s * ry + dx, nadir.y() + s * rx + c * ry + dy, std::remainder(p.yaw + dyaw, 2 * M_PI)};
}

std::vector<Sighting> report(const std::vector<Sighting>& truth, const Calibration& cal, const emu::Vec3& nadir,
                             const Noise& noise, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Sighting> out;
  for (const Sighting& t : truth) {
    Pose2 p = cal.apply(t.pose, nadir);
    // drawn for every AGV, lost or not: the same seed gives the same noise whatever is lost
    p.x += noise.pos_sigma * n(rng);
    p.y += noise.pos_sigma * n(rng);
    p.yaw = std::remainder(p.yaw + noise.yaw_sigma * n(rng), 2 * M_PI);
    if (u(rng) < noise.dropout) continue;
    out.push_back({t.agv, p});
  }
  return out;
}

std::vector<Picture> Outbox::out(double now) {
  std::vector<Picture> ready;
  while (!pending_.empty() && pending_.front().due <= now + 1e-9) {
    ready.push_back(std::move(pending_.front()));
    pending_.pop_front();
  }
  return ready;
}

}  // namespace agv_tracker
