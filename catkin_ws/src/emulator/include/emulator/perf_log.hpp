// The performance log (perf.csv): one line per frame.
#pragma once
#include <cstdint>
#include <string>

#include "emulator/line_file.hpp"

namespace emu {

class PerfLog {
 public:
  bool open(const std::string& path);
  void write(std::uint64_t frame, double sim_time, double wall_ms, std::uint64_t overruns, size_t entities,
             size_t moving, size_t devices);
  void flush();
  void close();

 private:
  LineFile file_;
};

}  // namespace emu
