#include "emulator/pacer.hpp"

#include <time.h>

#include <chrono>
#include <string>
#include <thread>

namespace emu {

bool parse_pace_mode(const std::string& s, PaceMode& out) {
  if (s == "realtime")
    out = PaceMode::Realtime;
  else if (s == "free")
    out = PaceMode::Free;
  else if (s == "step")
    out = PaceMode::Step;
  else
    return false;
  return true;
}

const char* pace_mode_name(PaceMode m) {
  switch (m) {
    case PaceMode::Realtime:
      return "realtime";
    case PaceMode::Free:
      return "free";
    case PaceMode::Step:
      return "step";
  }
  return "?";
}

namespace {
std::int64_t now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
void sleep_until_ns(std::int64_t t) {
  timespec ts{time_t(t / 1000000000), long(t % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}
}  // namespace

Pacer::Pacer(Emulator& emu, PaceMode mode, double rate_factor) : emu_(emu), mode_(mode), factor_(rate_factor) {
  if (!(factor_ > 0)) factor_ = 1.0;
  if (mode_ == PaceMode::Step) paused_ = true;
  frames_run_ = emu_.frame();
  sim_time_run_ = emu_.sim_time();
}

void Pacer::stop() {
  {
    std::lock_guard<std::mutex> lk(m_);  // a waiter between its check and its sleep must not miss it
    stop_ = true;
  }
  cv_.notify_all();
}

std::string Pacer::refuse_step(std::uint64_t n) const {
  if (n == 0) return "frames must be at least 1";
  if (mode_ != PaceMode::Step && !paused_)
    return std::string("the emulator runs in ") + pace_mode_name(mode_) +
           " mode: step runs frames only in step mode or while paused (call pause first)";
  const double max_frames = kMaxStepSeconds / emu_.frame_period();
  if (double(n) > max_frames)
    return "frames " + std::to_string(n) + " is more than one hour of sim time (" +
           std::to_string(std::uint64_t(max_frames)) + " frames at this scene's frame rate): ask for fewer";
  return "";
}

void Pacer::pause() {
  paused_ = true;
  cv_.notify_all();  // a reset waiting for its first frame will get none
}

bool Pacer::reset(double timeout_s) {
  std::unique_lock<std::mutex> lk(m_);
  const std::uint64_t ticket = ++resets_wanted_;
  cv_.notify_all();
  return cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] {
    return stop_ || (resets_done_ >= ticket && (paused_ || frames_run_ > reset_frame_));
  }) && resets_done_ >= ticket;
}

void Pacer::reset_if_asked() {
  std::uint64_t wanted;
  {
    std::lock_guard<std::mutex> lk(m_);
    wanted = resets_wanted_;
  }
  if (wanted == resets_done_) return;  // only this thread changes resets_done_
  emu_.reset();
  {
    std::lock_guard<std::mutex> lk(m_);
    resets_done_ = wanted;
    reset_frame_ = emu_.frame();
  }
  reanchor_ = true;  // the reset's time is not the schedule's
  cv_.notify_all();
}

void Pacer::resume() {
  if (mode_ == PaceMode::Step) return;  // step mode only advances on request
  reanchor_ = true;
  paused_ = false;
  cv_.notify_all();
}

bool Pacer::step(std::uint32_t n, double timeout_s, std::uint64_t& frame, double& sim_time) {
  std::unique_lock<std::mutex> lk(m_);
  if (!refuse_step(n).empty()) {
    frame = frames_run_;
    sim_time = sim_time_run_;
    return false;
  }
  const std::uint64_t target = frames_run_ + steps_wanted_ + n;
  steps_wanted_ += n;
  cv_.notify_all();
  bool ok = cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), [&] { return stop_ || frames_run_ >= target; });
  frame = frames_run_;
  sim_time = sim_time_run_;
  return ok && frames_run_ >= target;
}

bool Pacer::wait_for_lockstep() {
  if (take_acks_) take_acks_(0.0);  // those that came during the frame first
  if (lockstep_udp_) lockstep_udp_->take_acks();
  const std::int64_t now = now_ns();
  std::vector<Lockstep::Change> changes;
  std::string& holder = holder_;
  const double horizon = lockstep_->horizon(now * 1e-9, &changes, &holder);
  // the time since the last look went to the client that held the frame back then
  if (!waiting_for_.empty()) lockstep_->charge(waiting_for_, (now - looked_ns_) * 1e-9, false);
  looked_ns_ = now;
  for (const auto& c : changes)
    emu_.events().write("emulator", "lockstep", JsonFields().add("client", c.client).add("what", c.what));
  if (!lockstep_ready_) lockstep_ready_ = lockstep_->clients() >= lockstep_wait_for_;
  // the UDP clients this frame reaches are told now, held for or not (one that wakes sooner
  // than it holds runs the cycles in between while the world goes on)
  if (lockstep_udp_) {
    lockstep_udp_->tell_due(emu_.sim_time());
    lockstep_udp_->keep_alive();  // a client told nothing for long (its next cycle far off) still hears us
  }
  // a frame that begins before every client's next cycle may run: the clock then reaches (or
  // passes, by less than a frame) that cycle's time, and the client wakes. Within 1 us counts
  // as at the cycle: the clients' cycle times are float sums, the clock whole nanoseconds, and
  // a client takes itself as due within the same 1 us (emulator_msgs.lockstep.DUE_EPS).
  if (lockstep_ready_ && emu_.sim_time() + 1e-6 < horizon) {
    waiting_for_.clear();
    return true;
  }
  if (holder != waiting_for_ && !holder.empty()) lockstep_->charge(holder, 0.0, true);
  waiting_for_ = holder;
  // keep serving device calls while waiting: a client's commands for this frame may come
  // through them, and an ack wakes the wait at once
  if (idle_) idle_(0.0);
  if (lockstep_udp_ && lockstep_udp_->has(holder))
    lockstep_udp_->wait(0.001);  // its ack wakes the wait at once; a /lockstep one is taken next look
  else if (take_acks_)
    take_acks_(0.001);
  else
    lockstep_->wait_for_ack(0.001);
  return false;
}

void Pacer::run(double duration) {
  const std::int64_t period_ns = std::int64_t(emu_.frame_period() / factor_ * 1e9);
  std::int64_t anchor = 0;  // wall time of frame `anchor_frame`'s scheduled start
  std::uint64_t anchor_frame = 0;
  auto finished = [&] { return stop_ || (duration > 0 && emu_.sim_time() >= duration - 1e-9); };
  while (!finished()) {
    reset_if_asked();
    bool requested = false;
    {
      std::lock_guard<std::mutex> lk(m_);
      requested = steps_wanted_ > 0;
      if (requested) --steps_wanted_;
    }
    if (!requested && paused_) {
      if (lockstep_udp_) {  // their acks wait; the clients hear that someone is there
        lockstep_udp_->take_acks();
        lockstep_udp_->keep_alive();
      }
      if (idle_)
        idle_(0.001);
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (mode_ == PaceMode::Realtime && !requested) {
      if (reanchor_) {
        reanchor_ = false;
        anchor = now_ns();
        anchor_frame = emu_.frame();
      }
      const std::int64_t due = anchor + std::int64_t(emu_.frame() - anchor_frame) * period_ns;
      std::int64_t now = now_ns();
      if (now < due) {
        sleep_until_ns(due);
        now = now_ns();
      }
      if (start_errors_.size() < 10000000) start_errors_.push_back(float((now - due) / 1000.0));
      if (now - due > period_ns) {
        // More than a whole frame behind (counted as an overrun by the frame that caused it):
        // restart the schedule from here rather than racing to catch up in a burst of frames.
        anchor = now;
        anchor_frame = emu_.frame();
      }
    }
    if (mode_ == PaceMode::Free && !requested && lockstep_ && !wait_for_lockstep()) continue;  // not yet
    const std::int64_t t0 = now_ns();
    emu_.step();
    if (mode_ == PaceMode::Realtime && !requested && now_ns() - t0 > period_ns) emu_.count_overrun();
    {
      // under the lock: a step() that has just found the frame not yet run must be asleep before
      // it is told, or the wakeup is lost (and in step mode no later frame would tell it again)
      std::lock_guard<std::mutex> lk(m_);
      frames_run_ = emu_.frame();
      sim_time_run_ = emu_.sim_time();
    }
    cv_.notify_all();
  }
  stop();
}

}  // namespace emu
