// The sim thread's scheduling priority (`--sim-priority`), and the workers' way back to normal.
//
// In realtime mode a frame that waits for a CPU is late: on a loaded machine (a launch's dozen
// nodes starting on two cores) the frames overran while the world had nothing to compute. At
// SCHED_FIFO the sim thread, which sleeps between frames, gets a CPU as soon as a frame is due.
// Threads inherit their creator's policy, so a worker started from the sim thread (a camera's
// render, a server of a device added while running) calls run_at_normal_priority() first: a
// 0.3 s render at FIFO priority would take a core from every other process.
#pragma once
#include <string>

namespace emu {

// The calling thread to SCHED_FIFO at `priority` (1-99); false with `why` (no permission, say).
bool run_at_fifo_priority(int priority, std::string& why);

// The calling thread back to SCHED_OTHER if it runs at a real-time policy (a no-op otherwise).
void run_at_normal_priority();

}  // namespace emu
