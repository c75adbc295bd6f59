#include "scan.hpp"

#include <cmath>
#include <limits>

namespace laser_scanner {

std::vector<float> sweep(const emu::RayView& rays, const emu::Pose& pose, const ScanSpec& spec,
                         const std::function<bool(emu::EntityId)>& ignored, std::mt19937_64& rng) {
  const int n = spec.beams;
  std::vector<emu::Vec3> origins(n, pose.p), dirs(n);
  for (int i = 0; i < n; ++i) {
    const double a = spec.angle_min() + i * spec.angle_increment();
    dirs[i] = pose.q * emu::Vec3(std::cos(a), std::sin(a), 0);
  }
  // The beams pass over what it ignores (its own vehicle, its load) in the same traversal.
  const auto hits = rays.raycast_batch(origins, dirs, spec.range_max, ignored ? &ignored : nullptr);
  std::vector<double> hit(n, -1.0);
  for (int i = 0; i < n; ++i)
    if (hits[i] && hits[i]->distance <= spec.range_max) hit[i] = hits[i]->distance;
  std::normal_distribution<double> noise(0.0, spec.noise_sigma > 0 ? spec.noise_sigma : 1.0);
  std::uniform_real_distribution<double> chance(0.0, 1.0);
  std::vector<float> ranges(n);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int i = 0; i < n; ++i) {
    // drawn for every beam, hit or not: a seed gives the same noise whatever the scene holds
    const double e = spec.noise_sigma > 0 ? noise(rng) : 0.0;
    const bool dropped = spec.dropout > 0 && chance(rng) < spec.dropout;
    if (hit[i] < 0 || dropped) {
      ranges[i] = kInf;
    } else {
      const double r = hit[i] + e;
      ranges[i] = r < spec.range_min ? -kInf : r > spec.range_max ? kInf : float(r);
    }
  }
  return ranges;
}

bool Field::contains(double range, double angle, double grow) const {
  if (length <= 0 || !std::isfinite(range)) return false;
  const double x = range * std::cos(angle), y = range * std::sin(angle);
  return x >= 0 && x <= length + grow && std::abs(y) <= width / 2;
}

int field_state(const std::vector<float>& ranges, const ScanSpec& spec, const Field& protective, const Field& warning,
                double grow) {
  int state = 0;
  for (std::size_t i = 0; i < ranges.size() && state < 2; ++i) {
    const double a = spec.angle_min() + double(i) * spec.angle_increment();
    if (protective.contains(ranges[i], a, grow))
      state = 2;
    else if (warning.contains(ranges[i], a, grow))
      state = 1;
  }
  return state;
}

}  // namespace laser_scanner
