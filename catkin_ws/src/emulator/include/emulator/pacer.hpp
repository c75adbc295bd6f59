// Pacing of the frame loop: realtime (to the wall clock, times a factor), free (as fast as
// possible) and step (only on request). Pause, resume and step requests are thread-safe, so a
// ROS service thread can drive a loop that runs on the simulation thread.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "emulator/emulator.hpp"
#include "emulator/lockstep.hpp"
#include "emulator/lockstep_udp.hpp"

namespace emu {

enum class PaceMode { Realtime, Free, Step };
bool parse_pace_mode(const std::string& s, PaceMode& out);
const char* pace_mode_name(PaceMode m);

class Pacer {
 public:
  Pacer(Emulator& emu, PaceMode mode, double rate_factor = 1.0);

  // Called on the sim thread while nothing is due (paused or step mode): deliver what is queued,
  // waiting at most `max_wait_s` for it. Without it the pacer just sleeps.
  void set_idle(std::function<void(double max_wait_s)> idle) { idle_ = std::move(idle); }

  // Free mode waits for these controllers (see lockstep.hpp); with wait_for > 0 it runs no frame
  // before that many have joined (so that start-up does not race through idle sim time).
  // `take_acks(max_wait_s)`, if given, brings the acks in on the sim thread (waiting at most that
  // long for one, 0: only those already there); without it they come from another thread.
  void set_lockstep(Lockstep* lockstep, std::size_t wait_for = 0, std::function<void(double)> take_acks = {}) {
    lockstep_ = lockstep;
    lockstep_wait_for_ = wait_for;
    take_acks_ = std::move(take_acks);
  }
  // ... and the clients that ack over UDP (lockstep_udp.hpp), told by it when they are due.
  void set_lockstep_udp(lockstep_udp::Endpoint* udp) { lockstep_udp_ = udp; }

  // Runs frames until `duration` seconds of sim time (<= 0: no limit) or until stop() is called.
  void run(double duration);
  void stop();
  void stop_from_signal() { stop_ = true; }  // async-signal-safe: the loop sees it within a frame

  // Thread-safe control.
  // A step request asks for at most this much sim time: more is surely a mistake (a frame count
  // of 2^32 - 1 ran unpaced for minutes and filled the disk with perf lines).
  static constexpr double kMaxStepSeconds = 3600;
  // Why a request for n frames is refused now ("" if it is not): step runs frames only in step
  // mode or while paused (elsewhere the loop already runs them, paced), 1 .. one hour of them.
  std::string refuse_step(std::uint64_t n) const;
  // Runs n frames (in step mode or while paused) and returns when they are done; false if the
  // request is refused (see refuse_step), the loop stopped first or `timeout_s` passed.
  bool step(std::uint32_t n, double timeout_s, std::uint64_t& frame, double& sim_time);
  // Asks the sim thread to reset the emulator (Emulator::reset) between two frames, and returns
  // when it has and, while frames run, once the first frame of the new run is done (paused or in
  // step mode no frame runs, and it returns at once). false if the loop stopped first or
  // `timeout_s` passed.
  bool reset(double timeout_s);
  void pause();
  void resume();
  bool paused() const { return paused_; }
  PaceMode mode() const { return mode_; }

  // Realtime: how late each frame started against its schedule (µs), for the jitter benchmark.
  const std::vector<float>& start_errors_us() const { return start_errors_; }

 private:
  Emulator& emu_;
  PaceMode mode_;
  double factor_;
  std::function<void(double)> idle_;
  Lockstep* lockstep_ = nullptr;
  std::size_t lockstep_wait_for_ = 0;
  std::function<void(double)> take_acks_;
  lockstep_udp::Endpoint* lockstep_udp_ = nullptr;
  bool lockstep_ready_ = false;
  bool wait_for_lockstep();     // true when the next frame may run (false: stop, or keep waiting)
  std::string waiting_for_;     // the client the next frame waits for ("" while it does not wait)
  std::string holder_;          // the horizon's client at the last look (kept: no allocation a look)
  std::int64_t looked_ns_ = 0;  // when the pacer last looked at the horizon
  std::atomic<bool> stop_{false};
  std::atomic<bool> paused_{false};
  std::atomic<bool> reanchor_{true};
  // Guards the request count and what the loop has run, which step() waits on from other
  // threads: they never read the emulator itself, which the sim thread changes meanwhile.
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::uint64_t steps_wanted_ = 0;  // frames requested by step() and not yet run
  std::uint64_t frames_run_ = 0;    // the emulator's frame after the last one the loop ran
  double sim_time_run_ = 0;
  std::uint64_t resets_wanted_ = 0, resets_done_ = 0;
  std::uint64_t reset_frame_ = 0;  // the frame at which the last reset was done
  void reset_if_asked();
  std::vector<float> start_errors_;
};

}  // namespace emu
