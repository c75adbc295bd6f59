// The emulator's command line.
#pragma once
#include <string>
#include <vector>

#include "emulator/pacer.hpp"

namespace emu {

struct CliOptions {
  std::string scene;
  PaceMode mode = PaceMode::Realtime;
  double rate_factor = 1.0;
  double duration = 0;  // sim seconds; 0: until stopped
  std::string out_dir;
  unsigned long seed = 0;
  bool seed_given = false;
  double tf_rate = -1;            // <0: the scene's
  double clock_rate = -1;         // <0: the scene's
  std::size_t lockstep_wait = 0;  // free mode: lockstep clients to wait for before the first frame
  double lockstep_drop = 5.0;     // wall s of silence after which a lockstep client is dropped
  int sim_priority = 0;           // realtime mode: SCHED_FIFO priority of the frames (0: normal)
  int lockstep_port = 0;          // free mode: UDP acks on this port (0: any free one; -1: none)
  bool start_master = false;
  bool no_ros = false;
  bool keep_going = false;
  bool list_devices = false;
  bool markdown = false;  // --list-devices as the READMEs' tables
  bool help = false;
  std::vector<std::string> python_paths;
  std::vector<std::string> fault_plans;  // --faults FILE
};

// Throws std::invalid_argument with a message naming the bad option.
CliOptions parse_cli(int argc, char** argv);
const char* usage();

}  // namespace emu
