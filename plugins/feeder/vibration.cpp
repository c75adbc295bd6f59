#include "vibration.hpp"

#include <cmath>

namespace emu::feeder {

bool parse_pattern(const std::string& s, Pattern& out) {
  if (s == "triangle")
    out = Pattern::Triangle;
  else if (s == "sine")
    out = Pattern::Sine;
  else
    return false;
  return true;
}

double Vibration::phase_offset(double t) const {
  // Periods counted in whole numbers first: a long run must not drift in phase.
  const double cycles = t * frequency;
  const double frac = cycles - std::floor(cycles);
  if (pattern == Pattern::Triangle) return frac < 0.5 ? 2 * frac : 2 * (1 - frac);
  return 0.5 * (1 - std::cos(2 * M_PI * frac));
}

}  // namespace emu::feeder
