// The performance log (perf.csv): one line per frame.
#pragma once
#include <cstdint>
#include <cstdio>
#include <string>

namespace emu {

class PerfLog {
 public:
  ~PerfLog() { close(); }
  bool open(const std::string& path);
  void write(std::uint64_t frame, double sim_time, double wall_ms, std::uint64_t overruns,
             size_t entities, size_t moving, size_t devices);
  void flush();
  void close();

 private:
  std::FILE* f_ = nullptr;
};

}  // namespace emu
