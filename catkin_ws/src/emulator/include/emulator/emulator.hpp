// The emulator core: a world, its devices and the frame of docs/architecture.md, with no ROS in it.
// The ROS bridge and the Python host plug into the frame through FrameHooks.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "emulator/device.hpp"
#include "emulator/event_log.hpp"
#include "emulator/perf_log.hpp"
#include "emulator/scene.hpp"
#include "emulator/workpieces.hpp"
#include "emulator/world.hpp"

namespace emu {

// Parts outside the core that take part in every frame.
class FrameHooks {
 public:
  virtual ~FrameHooks() = default;
  virtual void deliver() {}                 // phase 1: queued messages and calls
  virtual void publish(const StepInfo&) {}  // phase 6
  virtual void on_reset() {}                // after the emulator's reset, before the next frame
  // A facility of `type` for the device (DeviceContext::facility), or nullptr if this part gives
  // none of that type; asked once per device and type, and owned by the part. The ROS bridge
  // gives a ROS node handle whose callbacks run as the device's hooks do: a callback that throws
  // faults the device (through `device.fault`), and a faulted device gets none.
  virtual void* facility(DeviceContext& /*device*/, const std::type_info& /*type*/) { return nullptr; }
};

struct DeviceState;  // one configured device, with its bookkeeping

struct EmulatorOptions {
  unsigned long seed = 0;
  bool seed_given = false;
  bool keep_going = false;  // devices that fail to configure are faulted instead of fatal
  std::string out_dir;      // "" : no output files
  // Asked between entities and devices while configuring: true stops the start (Interrupted).
  std::function<bool()> interrupted;
};

// configure() was asked to stop (a signal): not an error of the scene.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FrameStats {
  double last_ms = 0;  // wall time of the last frame's work
  double max_ms = 0;
  double sum_ms = 0;
  std::uint64_t frames = 0;
  std::uint64_t overruns = 0;
};

class Emulator {
 public:
  Emulator(Scene scene, const DeviceRegistry& registry, EmulatorOptions options);
  ~Emulator();

  void add_hooks(FrameHooks* hooks) { hooks_.push_back(hooks); }
  const EmulatorOptions& options() const { return options_; }
  // Creates the world and configures every device (priority, then scene order).
  // Throws ConfigError listing every device that failed, unless keep_going.
  void configure();
  // Runs one frame: deliver, pre_step, physics, contacts, post_step, publish.
  StepInfo step();
  void shutdown();  // devices' shutdown(), closes logs; idempotent

  // Reset (on the sim thread, between frames): every active fault ends, the workpieces go, the
  // world is back as configure() left it, the random generators are seeded again, and every
  // device's reset() runs in call order (a device faulted by an error gets that chance too: it
  // runs again unless reset() fails). Sim time and frame numbers go on; run time starts at 0.
  void reset();
  // Devices added to the running plant (between frames, on the sim thread), entries as a scene
  // file's `devices:` (see parse_devices, which checks them). Each is configured as at the start
  // and joins the plant: scheduled from now, in call order by its priority, and a reset takes it
  // back to the state it was added in. Not served by IO servers made at the start. All entries
  // are checked before any is configured; a device whose configure() fails is not added, and
  // what it made is removed. Returns the names added and, if any failed, why (`error`).
  struct Added {
    std::vector<std::string> names;
    std::string error;
  };
  Added add_devices(const std::vector<DeviceSpec>& specs);
  // The same from YAML text; errors name `origin` and the line.
  Added add_devices(const std::string& yaml_text, const std::string& origin);
  // One device's reset() (its active faults stay, and are told again). "" done, else why not.
  std::string reset_device(const std::string& name);
  // A declared fault of `device` begins now for `duration` s of sim time (0: until cleared),
  // with `params` as YAML or JSON text ("" for none). "" when it began, else why it is refused.
  std::string inject_fault(const std::string& device, const std::string& fault, double duration,
                           const std::string& params, const std::string& source = "request");
  // Ends an active fault ("" for every fault of the device). "" when done, else why not.
  std::string clear_fault(const std::string& device, const std::string& fault);
  // Since the start or the last reset, reckoned as sim time is (frames / rate), so that a reset
  // run sees the very numbers its first run saw.
  double run_time() const { return double(frame() - run_start_frame_) / scene_.settings.frame_rate; }

  World& world() { return *world_; }
  WorkpieceManager& workpieces() { return *workpieces_; }
  EventLog& events() { return events_; }
  const Scene& scene() const { return scene_; }
  // Safe to read from any thread (a control thread reports where the loop is).
  std::uint64_t frame() const { return frame_.load(std::memory_order_relaxed); }
  // frame / rate rather than frame * period: 201 / 100 is 2.01, 201 * 0.01 is 2.0100000000000002.
  double sim_time() const { return double(frame()) / scene_.settings.frame_rate; }
  double frame_period() const { return scene_.settings.frame_period(); }
  FrameStats& stats() { return stats_; }
  void count_overrun() { ++stats_.overruns; }

  struct DeviceInfo {
    std::string name, type;
    bool faulted;
    std::string fault;
    std::uint64_t calls;
    double busy_ms;  // wall time spent in its hooks
    DiagnosticValues values;
    std::vector<std::string> faults;  // the injected faults it suffers now
  };
  std::vector<DeviceInfo> device_infos() const;
  size_t device_count() const { return devices_.size(); }
  Device* device(const std::string& name);  // for tests
  // A port to a declared IO point of a device (see io_points.hpp); nullptr and `why` if none.
  IoPort* io_port(const std::string& device, const std::string& point, std::string& why);

 private:
  friend struct DeviceState;
  template <typename F>
  void run_hook(DeviceState& d, const char* hook, F&& f);  // a template: no std::function to allocate per call
  void dispatch_contacts();
  void mark_faulted(DeviceState& d, const std::string& hook, const std::string& why);
  // configure(), in its steps
  std::unique_ptr<DeviceState> make_device(const DeviceSpec& spec, unsigned long seed,
                                           std::vector<std::string>& errors);
  void link_needs(std::vector<std::string>& errors);
  void link_needs_of(DeviceState& d, const std::map<std::string, DeviceState*>& by_name,
                     std::vector<std::string>& errors);
  // `fault_event`: whether a failure is the scene's device_fault (at the start) or only refused
  void configure_device(DeviceState& d, std::vector<std::string>& errors, bool fault_event = true);
  void throw_if_errors(const std::vector<std::string>& errors) const;
  // faults (emulator_faults.cpp)
  DeviceState* state_of(const std::string& name);
  void plan_faults(std::vector<std::string>* errors);  // the scene's faults:, from run time 0
  void update_faults();                                // ends what is over, begins what is due
  void end_fault(DeviceState& d, const std::string& fault, const char* why);

  Scene scene_;
  const DeviceRegistry& registry_;
  EmulatorOptions options_;
  std::unique_ptr<SteppedWorld> world_;
  std::unique_ptr<WorkpieceManager> workpieces_;
  EventLog events_;
  PerfLog perf_;
  std::vector<std::unique_ptr<DeviceState>> devices_;  // in call order
  // Devices refused while running after their configure() had begun: kept (faulted, out of
  // every loop), since what they reached may still point at their context (the Python host's
  // record of it, a ROS callback wrapper)
  std::vector<std::unique_ptr<DeviceState>> refused_;
  std::unordered_map<EntityId, std::vector<DeviceState*>> contact_listeners_;
  std::vector<FrameHooks*> hooks_;
  std::vector<std::pair<DeviceState*, StepInfo>> due_;  // the devices that run in this frame
  std::atomic<std::uint64_t> frame_{0};
  unsigned long seed_ = 0;
  std::uint64_t run_start_frame_ = 0;  // the frame the start or the last reset came after
  struct PlannedFault {
    const FaultPlan* plan;
    DeviceState* device;
    double next;  // run time of its next beginning; < 0: no more
  };
  std::vector<PlannedFault> planned_;
  // IO ports handed out (io_points.cpp): one per (device, point), kept for the emulator's life
  struct IoPortStore;
  struct IoPortStoreDeleter {
    void operator()(IoPortStore* s) const;
  };
  std::unique_ptr<IoPortStore, IoPortStoreDeleter> io_ports_;
  std::size_t faults_active_ = 0;  // over all devices
  std::mt19937_64 fault_rng_;
  FrameStats stats_;
  double last_cpu_ms_ = 0;
  std::chrono::steady_clock::time_point last_frame_end_;  // for the next frame's wait_ms
  bool shut_down_ = false;
};

std::uint64_t stable_hash(const std::string& s);  // FNV-1a: seeds that do not change between runs

}  // namespace emu
