// A number as an error message shows it: %g, so 0.1 reads "0.1" and 1e300 "1e+300".
#pragma once
#include <cstdio>
#include <string>

namespace emu {

inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace emu
