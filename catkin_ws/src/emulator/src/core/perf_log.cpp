#include "emulator/perf_log.hpp"

#include <cstdio>

namespace emu {

bool PerfLog::open(const std::string& path) {
  if (!file_.open(path)) return false;
  file_.add(
      "frame,sim_time,frame_wall_ms,frame_cpu_ms,overruns,entities,moving_entities,moved_entities,devices,physics_"
      "ms,wait_ms\n");
  return true;
}

void PerfLog::write(const PerfSample& s) {
  if (!file_.is_open()) return;
  char line[200];
  std::snprintf(line, sizeof line, "%llu,%.6f,%.6f,%.6f,%llu,%zu,%zu,%zu,%zu,%.6f,%.6f\n",
                static_cast<unsigned long long>(s.frame), s.sim_time, s.wall_ms, s.cpu_ms,
                static_cast<unsigned long long>(s.overruns), s.entities, s.moving, s.moved, s.devices, s.physics_ms,
                s.wait_ms);
  file_.add(line);
}

void PerfLog::flush() { file_.flush(); }

void PerfLog::close() { file_.close(); }

}  // namespace emu
