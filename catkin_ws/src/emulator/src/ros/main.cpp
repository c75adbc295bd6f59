// rosrun emulator emulator SCENE [options]: see cli.cpp for the options.
#include <arpa/inet.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <iostream>
#include <mutex>

#include <ros/ros.h>

#include "cli.hpp"
#include "device_list.hpp"
#include "emulator/emulator.hpp"
#include "emulator/pacer.hpp"
#include "emulator/plugin_loader.hpp"
#include "emulator/python_host.hpp"
#include "emulator/thread_priority.hpp"
#include "master.hpp"
#include "master_watch.hpp"
#include "ros_bridge.hpp"

namespace {

emu::Pacer* g_pacer = nullptr;
volatile sig_atomic_t g_stop = 0;
// Until a master may have been started for us, nothing can be lost: a signal ends the process at
// once (a 100,000-entity scene takes seconds to load). From then on it asks the start-up and
// the frame loop to stop, which they see within a second.
volatile sig_atomic_t g_exit_at_once = 1;

void on_signal(int sig) {
  if (g_exit_at_once) {
    static const char msg[] = "emulator: stopped by a signal while loading the scene\n";
    ssize_t ignored = write(2, msg, sizeof msg - 1);
    (void)ignored;
    _exit(128 + sig);
  }
  g_stop = 1;
  if (g_pacer) g_pacer->stop_from_signal();
}

void install_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// The UDP lockstep endpoint where this host's ROS nodes are reached (ROS_IP, else ROS_HOSTNAME,
// else loopback), so where its lockstep clients on any host send; a host name is bound on every
// address and advertised by name. A port that cannot be bound is said and left out (the clients
// then ack on /lockstep), never fatal. `advertised` gets "host:port".
std::unique_ptr<emu::lockstep_udp::Endpoint> open_lockstep_udp(emu::Lockstep& lockstep, int port,
                                                               std::string& advertised) {
  advertised.clear();
  if (port < 0) return nullptr;
  const char* ip = std::getenv("ROS_IP");
  const char* name = std::getenv("ROS_HOSTNAME");
  const std::string host = ip && *ip ? ip : name && *name ? name : "127.0.0.1";
  in_addr probe{};
  const bool literal = inet_pton(AF_INET, host.c_str(), &probe) == 1;
  try {
    auto ep = std::make_unique<emu::lockstep_udp::Endpoint>(lockstep, literal ? host : "0.0.0.0", port);
    advertised = host + ":" + std::to_string(ep->port());
    return ep;
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "[emulator] %s; lockstep clients ack on /lockstep only\n", e.what());
    return nullptr;
  }
}

// Where a free-mode run's time went, client by client (on stderr and in the event log): the
// first thing to read when free mode runs slower than expected.
void report_lockstep_waits(const emu::Lockstep& lockstep, emu::EventLog& events) {
  auto waited = lockstep.waited();
  std::vector<std::pair<std::string, emu::Lockstep::Waited>> by_time(waited.begin(), waited.end());
  std::sort(by_time.begin(), by_time.end(),
            [](const auto& a, const auto& b) { return a.second.seconds > b.second.seconds; });
  for (const auto& [client, w] : by_time) {
    std::fprintf(stderr, "[emulator] lockstep: frames waited %.3f s of wall time for %s (%llu frames)\n", w.seconds,
                 client.c_str(), static_cast<unsigned long long>(w.frames));
    events.write("emulator", "lockstep_waited",
                 emu::JsonFields().add("client", client).add("seconds", w.seconds).add("frames", long(w.frames)));
  }
}

}  // namespace

int main(int argc, char** argv) {
  emu::CliOptions opt;
  try {
    opt = emu::parse_cli(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "emulator: %s\n", e.what());
    return 2;
  }
  if (opt.help) {
    std::fputs(emu::usage(), stdout);
    return 0;
  }

  install_signals();
  emu::Scene scene;
  if (!opt.list_devices) {
    try {
      scene = emu::load_scene(opt.scene, opt.fault_plans);
    } catch (const emu::ConfigError& e) {
      std::fprintf(stderr, "emulator: scene error:\n%s\n", e.what());
      return 2;
    } catch (const std::exception& e) {  // e.g. yaml-cpp on input its parser cannot take
      std::fprintf(stderr, "emulator: scene error:\n%s: cannot read the scene: %s\n", opt.scene.c_str(), e.what());
      return 2;
    }
    for (const auto& w : scene.warnings) std::fprintf(stderr, "emulator: warning: %s\n", w.c_str());
  }
  emu::DeviceRegistry registry;
  emu::load_native_plugins(registry, emu::native_plugin_dirs());
  auto& python = emu::PythonHost::instance();
  std::vector<std::string> pypaths = opt.python_paths;
  pypaths.insert(pypaths.end(), scene.python_paths.begin(), scene.python_paths.end());
  python.register_types(registry, emu::PythonHost::device_dirs(pypaths));
  if (opt.list_devices) {
    std::fputs((opt.markdown ? emu::device_list_markdown(registry) : emu::device_list_text(registry)).c_str(), stdout);
    return 0;
  }

  pid_t master = 0;
  std::unique_ptr<emu::RosBridge> bridge;
  g_exit_at_once = 0;
  if (g_stop) return 0;
  if (!opt.no_ros) {
    emu::prepare_master_env(opt.start_master);
    ros::init(argc, argv, "emulator", ros::init_options::NoSigintHandler);
    std::string why;
    if (!emu::ensure_master(opt.start_master, why, master)) {
      std::fprintf(stderr, "emulator: %s\n", why.c_str());
      return 1;
    }
    ros::start();
    ros::param::set("/use_sim_time", true);  // nodes that ask for time get the emulator's
  }

  int rc = 0;
  {
    emu::EmulatorOptions eo;
    eo.seed = opt.seed;
    eo.seed_given = opt.seed_given;
    eo.keep_going = opt.keep_going;
    eo.out_dir = opt.out_dir;
    eo.interrupted = [] { return g_stop != 0; };
    emu::Emulator emulator(scene, registry, eo);
    emu::BridgeOptions bo;
    bo.tf_rate = opt.tf_rate >= 0 ? opt.tf_rate : scene.settings.tf_rate;
    bo.clock_rate = opt.clock_rate >= 0 ? opt.clock_rate : scene.settings.clock_rate;
    bo.diagnostics_rate = scene.settings.diagnostics_rate;
    if (!opt.no_ros) {
      bridge = std::make_unique<emu::RosBridge>(emulator, bo);
      emulator.add_hooks(bridge.get());
      python.enable_ros(ros::this_node::getName().substr(1) + "_py");
    }
    emulator.add_hooks(&python);
    try {
      emulator.configure();
    } catch (const emu::Interrupted&) {
      std::fprintf(stderr, "emulator: stopped by a signal while starting\n");
      emulator.shutdown();
      python.shutdown();
      if (!opt.no_ros) ros::shutdown();
      emu::stop_master(master);
      return 0;
    } catch (const emu::ConfigError& e) {
      std::fprintf(stderr, "emulator: cannot start the scene:\n%s\n", e.what());
      python.shutdown();
      if (!opt.no_ros) ros::shutdown();
      emu::stop_master(master);
      return 2;
    }
    emu::Pacer pacer(emulator, opt.mode, opt.rate_factor);
    g_pacer = &pacer;
    if (g_stop) pacer.stop();
    std::mutex lost_mutex;
    std::string master_lost;
    std::unique_ptr<emu::MasterWatch> watch;
    if (!opt.no_ros)
      watch = std::make_unique<emu::MasterWatch>(1.0, 5.0, [&](const std::string& why) {
        std::fprintf(stderr, "emulator: %s; stopping (exit 1) so that a respawn registers it again\n", why.c_str());
        {
          std::lock_guard<std::mutex> lk(lost_mutex);
          master_lost = why;
        }
        pacer.stop();
      });
    emu::Lockstep lockstep(opt.lockstep_drop);
    std::unique_ptr<emu::lockstep_udp::Endpoint> lockstep_udp;
    std::string lockstep_endpoint;  // "host:port", as advertised
    if (bridge) {
      // the endpoint is named before attach() sets ~mode, which clients wait for: a client that
      // saw the mode first took /lockstep for good (test_lockstep_udp.py, once in a loaded run)
      if (opt.mode == emu::PaceMode::Free)
        lockstep_udp = open_lockstep_udp(lockstep, opt.lockstep_port, lockstep_endpoint);
      bridge->advertise_lockstep_udp(lockstep_endpoint);
      bridge->attach(pacer);
      // while no frame runs (step mode, paused) calls are still answered: the C++ devices' and
      // the Python devices' (a call to a Python device in step mode would otherwise wait for a step)
      pacer.set_idle([&](double s) {
        bridge->idle(s);
        python.deliver();
      });
      if (opt.mode == emu::PaceMode::Free) {
        bridge->attach_lockstep(lockstep);
        pacer.set_lockstep(&lockstep, opt.lockstep_wait, [&](double s) { bridge->take_lockstep_acks(s); });
        pacer.set_lockstep_udp(lockstep_udp.get());
      }
      if (opt.mode != emu::PaceMode::Free && opt.lockstep_wait > 0) {
        std::fprintf(stderr, "[emulator] --lockstep-wait ignored: only free mode waits for lockstep clients\n");
      }
    }
    std::fprintf(stderr,
                 "[emulator] scene '%s': %zu entities, %zu devices, %s mode, %.0f Hz frames x %d substeps%s%s\n",
                 scene.settings.name.c_str(), emulator.world().entity_count(), emulator.device_count(),
                 emu::pace_mode_name(opt.mode), scene.settings.frame_rate, scene.settings.substeps,
                 opt.out_dir.empty() ? "" : ", output in ", opt.out_dir.c_str());
    if (opt.sim_priority > 0) {
      std::string why;
      if (emu::run_at_fifo_priority(opt.sim_priority, why))
        std::fprintf(stderr, "[emulator] frames at SCHED_FIFO priority %d\n", opt.sim_priority);
      else
        std::fprintf(stderr,
                     "[emulator] --sim-priority %d: cannot run at SCHED_FIFO (%s); the frames run at normal priority\n",
                     opt.sim_priority, why.c_str());
    }
    try {
      pacer.run(opt.duration);
    } catch (const std::exception& e) {
      // the world cannot be trusted any more (ODE failed in the step, say): stop with the logs whole
      std::fprintf(stderr, "emulator: stopped by an error in the frame loop: %s\n", e.what());
      emulator.events().write("emulator", "fatal_error", emu::JsonFields().add("error", std::string(e.what())));
      rc = 1;
    }
    g_pacer = nullptr;
    watch.reset();
    if (!master_lost.empty()) {
      emulator.events().write("emulator", "master_lost", emu::JsonFields().add("error", master_lost));
      rc = 1;
    }
    std::fprintf(stderr, "[emulator] stopped at frame %llu, sim time %.3f s, %llu overruns\n",
                 static_cast<unsigned long long>(emulator.frame()), emulator.sim_time(),
                 static_cast<unsigned long long>(emulator.stats().overruns));
    report_lockstep_waits(lockstep, emulator.events());
    // what came after the last look is read too, so that the account holds every datagram that
    // reached the endpoint before the stop (a sender's last burst, the stop right behind it)
    if (lockstep_udp) {
      lockstep_udp->take_acks();
      std::fprintf(stderr, "[emulator] lockstep over UDP (%s): %llu dues sent, %llu datagrams dropped\n",
                   lockstep_endpoint.c_str(), static_cast<unsigned long long>(lockstep_udp->dues_sent()),
                   static_cast<unsigned long long>(lockstep_udp->dropped()));
    }
    emulator.shutdown();
    python.shutdown();
    bridge.reset();
  }
  if (!opt.no_ros) ros::shutdown();
  emu::stop_master(master);
  return rc;
}
