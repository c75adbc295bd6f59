#include "emulator/lockstep.hpp"

#include <chrono>
#include <cmath>

namespace emu {

bool Lockstep::ack(const std::string& client, double done, double period, bool leaving, double wall_now,
                   double wake_in) {
  std::lock_guard<std::mutex> lk(m_);
  if (leaving) {
    if (clients_.erase(client)) changes_.push_back({client, "left"});
  } else {
    if (!std::isfinite(done) || !std::isfinite(period) || period <= 0) return false;
    if (!std::isfinite(wake_in) || wake_in <= 0 || wake_in > period) wake_in = period;
    auto it = clients_.find(client);
    if (it == clients_.end()) {
      it = clients_.emplace(client, Client{}).first;
      changes_.push_back({client, "joined"});
    }
    it->second.until = done + period;
    it->second.wake = done + wake_in;
    it->second.told = false;
    it->second.last_wall = wall_now;
  }
  ++acks_;
  cv_.notify_all();
  return true;
}

double Lockstep::horizon(double wall_now, std::vector<Change>* changes, std::string* holder) {
  std::lock_guard<std::mutex> lk(m_);
  double h = std::numeric_limits<double>::infinity();
  if (holder) holder->clear();
  for (auto it = clients_.begin(); it != clients_.end();) {
    if (wall_now - it->second.last_wall > drop_after_s_) {
      changes_.push_back({it->first, "dropped"});
      it = clients_.erase(it);
      continue;
    }
    if (it->second.until < h) {
      h = it->second.until;
      if (holder) *holder = it->first;
    }
    ++it;
  }
  if (changes) {
    changes->insert(changes->end(), changes_.begin(), changes_.end());
    changes_.clear();
  }
  return h;
}

void Lockstep::take_woken(double sim_time, std::vector<std::string>& out) {
  out.clear();
  std::lock_guard<std::mutex> lk(m_);
  // within 1 us counts as reached, as for the horizon (pacer.cpp)
  for (auto& [name, c] : clients_)
    if (!c.told && sim_time + 1e-6 >= c.wake) {
      c.told = true;
      out.push_back(name);
    }
}

void Lockstep::charge(const std::string& client, double seconds, bool new_frame) {
  std::lock_guard<std::mutex> lk(m_);
  Waited& w = waited_[client];
  w.seconds += seconds;
  if (new_frame) ++w.frames;
}

std::map<std::string, Lockstep::Waited> Lockstep::waited() const {
  std::lock_guard<std::mutex> lk(m_);
  return waited_;
}

bool Lockstep::wait_for_ack(double max_wait_s) {
  std::unique_lock<std::mutex> lk(m_);
  const std::uint64_t seen = acks_;
  return cv_.wait_for(lk, std::chrono::duration<double>(max_wait_s), [&] { return acks_ != seen; });
}

std::size_t Lockstep::clients() const {
  std::lock_guard<std::mutex> lk(m_);
  return clients_.size();
}

}  // namespace emu
