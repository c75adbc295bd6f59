#include "master_watch.hpp"

#include <chrono>
#include <cstdio>

#include <ros/master.h>
#include <ros/param.h>
#include <ros/this_node.h>

namespace emu {
namespace {

// Who the master is: its process id and run_id (a bare `rosmaster` sets none), asked for now
// (not from roscpp's parameter cache); "" when it does not answer.
std::string current_run_id() {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getPid", args, result, payload, false)) return "";
  std::string id = "pid " + std::to_string(int(payload));
  std::string run_id;
  if (ros::param::get("/run_id", run_id)) id += ", run_id " + run_id;
  return id;
}

}  // namespace

MasterWatch::MasterWatch(double period_s, double give_up_s, std::function<void(const std::string&)> on_lost)
    : period_s_(period_s), give_up_s_(give_up_s), on_lost_(std::move(on_lost)), run_id_(current_run_id()) {
  thread_ = std::thread([this] { run(); });
}

MasterWatch::~MasterWatch() {
  {
    std::lock_guard<std::mutex> lk(m_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void MasterWatch::run() {
  using clock = std::chrono::steady_clock;
  const std::string uri = ros::master::getURI();
  clock::time_point lost_since{};
  bool lost = false;
  std::unique_lock<std::mutex> lk(m_);
  while (!cv_.wait_for(lk, std::chrono::duration<double>(period_s_), [this] { return quit_; })) {
    lk.unlock();
    const std::string id = current_run_id();
    lk.lock();
    if (quit_) return;
    if (id.empty()) {
      if (!lost) {
        lost = true;
        lost_since = clock::now();
        std::fprintf(stderr, "[emulator] the ROS master at %s does not answer\n", uri.c_str());
      } else if (std::chrono::duration<double>(clock::now() - lost_since).count() >= give_up_s_) {
        on_lost_("the ROS master at " + uri + " has not answered for " + std::to_string(int(give_up_s_)) +
                 " s: no node can find the emulator's topics and services");
        return;
      }
      continue;
    }
    if (id != run_id_ && !run_id_.empty()) {
      on_lost_("the ROS master at " + uri + " restarted (" + run_id_ + " -> " + id +
               "): it knows none of the emulator's topics and services");
      return;
    }
    if (run_id_.empty()) run_id_ = id;
    if (lost) std::fprintf(stderr, "[emulator] the ROS master at %s answers again (the same run)\n", uri.c_str());
    lost = false;
  }
}

}  // namespace emu
