#include "cli.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace emu {

const char* usage() {
  return R"(usage: rosrun emulator emulator SCENE [options]
       rosrun emulator emulator --list-devices

Runs the devices of SCENE (a YAML scene file, see models/) in an ODE world behind ROS interfaces.

options:
  --mode realtime|free|step  pacing: to the wall clock (default), as fast as possible, or only
                             on ~step requests (also ~pause / ~resume in the other modes)
  --rate-factor X            realtime mode: run X times faster than the wall clock (default 1)
  --sim-priority N           realtime mode: run the frames at SCHED_FIFO priority N (1-99; needs
                             CAP_SYS_NICE or root, else a warning), so that a frame due gets a
                             CPU at once however busy the machine (default 0: normal)
  --lockstep-wait N          free mode: run no frame before N controllers are in lockstep (they
                             ack each cycle on /lockstep; free mode never runs ahead of them)
  --lockstep-drop S          free mode: stop waiting for a lockstep controller silent for S
                             seconds of wall time (default 5)
  --lockstep-port P          free mode: the UDP port lockstep clients may ack on instead of
                             /lockstep (0, the default: any free one; -1: none), named in the
                             parameter /emulator/lockstep_udp
  --duration S               stop after S seconds of sim time (default: run until SIGINT/SIGTERM)
  --out DIR                  write DIR/events.jsonl and DIR/perf.csv
  --seed N                   seed of every device's random numbers (default: the scene's)
  --tf-rate HZ               /tf publications per second of sim time (0: every frame)
  --clock-rate HZ            /clock publications per second of sim time (0: every frame;
                             /emulator/clock always has every frame)
  --python-path DIR          also look for Python devices in DIR (repeatable)
  --faults FILE              add FILE's faults: (scheduled or random, as in a scene) to the
                             scene's (repeatable): one scene, many fault plans
  --start-master             start a ROS master on loopback if none is reachable
  --no-ros                   run without ROS at all (no master needed; free or realtime only)
  --keep-going               a device that fails to configure is faulted instead of fatal
  --list-devices             list every loadable device type with its parameters, then exit
  --markdown                 with --list-devices: as the tables of the device READMEs
  --help                     this text

Exit codes: 0 done, 1 no ROS master (or runtime failure), 2 bad command line or scene.
)";
}

namespace {
double number(const std::string& opt, const char* v) {
  char* end = nullptr;
  double d = std::strtod(v, &end);
  if (!end || *end || !std::isfinite(d)) throw std::invalid_argument(opt + ": '" + v + "' is not a number");
  return d;
}
}  // namespace

CliOptions parse_cli(int argc, char** argv) {
  CliOptions o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h")
      o.help = true;
    else if (a == "--list-devices")
      o.list_devices = true;
    else if (a == "--markdown")
      o.markdown = true;
    else if (a == "--start-master")
      o.start_master = true;
    else if (a == "--no-ros")
      o.no_ros = true;
    else if (a == "--keep-going")
      o.keep_going = true;
    else if (a == "--mode") {
      std::string m = value();
      if (!parse_pace_mode(m, o.mode)) throw std::invalid_argument("--mode: '" + m + "' is not realtime, free or step");
    } else if (a == "--rate-factor") {
      o.rate_factor = number(a, value());
      if (o.rate_factor <= 0) throw std::invalid_argument("--rate-factor must be positive");
    } else if (a == "--lockstep-wait") {
      const double n = number(a, value());
      if (n < 0 || n != std::floor(n)) throw std::invalid_argument("--lockstep-wait must be a whole number >= 0");
      o.lockstep_wait = static_cast<std::size_t>(n);
    } else if (a == "--lockstep-drop") {
      o.lockstep_drop = number(a, value());
      if (o.lockstep_drop <= 0) throw std::invalid_argument("--lockstep-drop must be positive");
    } else if (a == "--sim-priority") {
      const double n = number(a, value());
      if (n < 0 || n > 99 || n != std::floor(n))
        throw std::invalid_argument("--sim-priority must be a whole number from 1 to 99 (0: normal)");
      o.sim_priority = int(n);
    } else if (a == "--lockstep-port") {
      const double n = number(a, value());
      if (n < -1 || n > 65535 || n != std::floor(n))
        throw std::invalid_argument("--lockstep-port must be a port number, 0 (any free one) or -1 (none)");
      o.lockstep_port = int(n);
    } else if (a == "--duration") {
      o.duration = number(a, value());
      if (o.duration < 0) throw std::invalid_argument("--duration must not be negative");
    } else if (a == "--out")
      o.out_dir = value();
    else if (a == "--seed") {
      double s = number(a, value());
      if (s < 0 || s != std::floor(s)) throw std::invalid_argument("--seed must be a whole number >= 0");
      o.seed = static_cast<unsigned long>(s);
      o.seed_given = true;
    } else if (a == "--clock-rate") {
      o.clock_rate = number(a, value());
      if (!(o.clock_rate >= 0 && o.clock_rate <= 10000))
        throw std::invalid_argument("--clock-rate must be between 0 and 10000 (Hz of sim time)");
    } else if (a == "--tf-rate") {
      o.tf_rate = number(a, value());
      if (o.tf_rate < 0) throw std::invalid_argument("--tf-rate must not be negative");
    } else if (a == "--faults")
      o.fault_plans.push_back(value());
    else if (a == "--python-path")
      o.python_paths.push_back(value());
    else if (a.rfind("__", 0) == 0 || a.find(":=") != std::string::npos)
      continue;  // ROS remaps (roslaunch)
    else if (a.rfind("--", 0) == 0)
      throw std::invalid_argument("unknown option " + a + " (see --help)");
    else if (o.scene.empty())
      o.scene = a;
    else
      throw std::invalid_argument("more than one scene given: '" + o.scene + "' and '" + a + "'");
  }
  if (!o.help && !o.list_devices && o.scene.empty()) throw std::invalid_argument("no scene file given (see --help)");
  if (o.no_ros && o.mode == PaceMode::Step)
    throw std::invalid_argument("--mode step needs ROS (the ~step service); drop --no-ros");
  if (o.sim_priority > 0 && o.mode != PaceMode::Realtime)
    throw std::invalid_argument(
        "--sim-priority is for realtime mode: a free-mode frame loop at real-time priority would take the CPU "
        "its lockstep clients need");
  if (o.lockstep_wait > 0 && o.no_ros)
    throw std::invalid_argument("--lockstep-wait needs ROS (lockstep clients ack on /lockstep); drop --no-ros");
  return o;
}

}  // namespace emu
