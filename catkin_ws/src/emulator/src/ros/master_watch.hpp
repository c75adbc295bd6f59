// Watches the ROS master: roscpp registers topics and services once, so a master that restarts
// (a new run_id) knows nothing of the emulator, and one that is gone cannot introduce a new
// subscriber to it. Either way the emulator would run on unseen: it is told to stop instead,
// with a clear message, so that a launch file's respawn brings it back onto the new master.
#pragma once
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace emu {

class MasterWatch {
 public:
  // `on_lost(why)` is called once, from the watch's own thread.
  MasterWatch(double period_s, double give_up_s, std::function<void(const std::string&)> on_lost);
  ~MasterWatch();

 private:
  void run();
  double period_s_, give_up_s_;
  std::function<void(const std::string&)> on_lost_;
  std::string run_id_;
  std::mutex m_;
  std::condition_variable cv_;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace emu
