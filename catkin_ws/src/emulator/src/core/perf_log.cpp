#include "emulator/perf_log.hpp"

namespace emu {

bool PerfLog::open(const std::string& path) {
  close();
  f_ = std::fopen(path.c_str(), "w");
  if (f_) std::fputs("frame,sim_time,frame_wall_ms,overruns,entities,moving_entities,devices\n", f_);
  return f_ != nullptr;
}

void PerfLog::write(std::uint64_t frame, double sim_time, double wall_ms, std::uint64_t overruns,
                    size_t entities, size_t moving, size_t devices) {
  if (!f_) return;
  std::fprintf(f_, "%llu,%.6f,%.6f,%llu,%zu,%zu,%zu\n", static_cast<unsigned long long>(frame), sim_time,
               wall_ms, static_cast<unsigned long long>(overruns), entities, moving, devices);
}

void PerfLog::flush() {
  if (f_) std::fflush(f_);
}

void PerfLog::close() {
  if (f_) std::fclose(f_);
  f_ = nullptr;
}

}  // namespace emu
