// The performance log (perf.csv): one line per frame.
#pragma once
#include <cstdint>
#include <string>

#include "emulator/line_file.hpp"

namespace emu {

struct PerfSample {
  std::uint64_t frame;
  double sim_time;
  double wall_ms;  // the frame's work, wall clock
  double cpu_ms;   // the process's CPU time in the frame (every thread: ROS, renderers too)
  std::uint64_t overruns;
  size_t entities, moving, moved, devices;  // moving: not static; moved: in this frame
  double physics_ms;  // of wall_ms, the world's step (collision and ODE): what a plain ODE program would spend
  // wall time from the end of the previous frame to the start of this one: pacing in realtime,
  // the lockstep clients in free mode, pauses. Free mode with wait_ms near wall_ms is client-bound.
  double wait_ms;
};

class PerfLog {
 public:
  bool open(const std::string& path);
  void write(const PerfSample& s);
  void flush();
  void close();

 private:
  LineFile file_;
};

}  // namespace emu
