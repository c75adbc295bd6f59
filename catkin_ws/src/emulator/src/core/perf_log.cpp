#include "emulator/perf_log.hpp"

#include <cstdio>

namespace emu {

bool PerfLog::open(const std::string& path) {
  if (!file_.open(path)) return false;
  file_.add("frame,sim_time,frame_wall_ms,overruns,entities,moving_entities,devices\n");
  return true;
}

void PerfLog::write(std::uint64_t frame, double sim_time, double wall_ms, std::uint64_t overruns, size_t entities,
                    size_t moving, size_t devices) {
  if (!file_.is_open()) return;
  char line[160];
  std::snprintf(line, sizeof line, "%llu,%.6f,%.6f,%llu,%zu,%zu,%zu\n", static_cast<unsigned long long>(frame),
                sim_time, wall_ms, static_cast<unsigned long long>(overruns), entities, moving, devices);
  file_.add(line);
}

void PerfLog::flush() { file_.flush(); }

void PerfLog::close() { file_.close(); }

}  // namespace emu
