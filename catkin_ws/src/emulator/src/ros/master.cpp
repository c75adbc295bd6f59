#include "master.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <regex>
#include <thread>

#include <ros/master.h>
#include <ros/ros.h>

namespace emu {

void prepare_master_env(bool start_master) {
  if (!start_master) return;
  if (!std::getenv("ROS_MASTER_URI")) setenv("ROS_MASTER_URI", "http://127.0.0.1:11311", 1);
  if (!std::getenv("ROS_IP") && !std::getenv("ROS_HOSTNAME")) setenv("ROS_IP", "127.0.0.1", 1);
}

bool ensure_master(bool start_master, std::string& message, pid_t& child) {
  child = 0;
  const std::string uri = ros::master::getURI();
  if (ros::master::check()) return true;
  if (!start_master) {
    message =
        "no ROS master is reachable at " + uri + ": start one (roscore), set ROS_MASTER_URI, or pass --start-master";
    return false;
  }
  std::smatch m;
  static const std::regex re(R"(^http://(127\.[0-9.]+|localhost):([0-9]+)/?$)");
  if (!std::regex_match(uri, m, re)) {
    message = "--start-master starts a master on loopback, but ROS_MASTER_URI is " + uri +
              ": unset it or point it at http://127.0.0.1:PORT";
    return false;
  }
  const std::string port = m[2];
  child = fork();
  if (child == 0) {
    setenv("ROS_IP", "127.0.0.1", 1);
    // A master of our own, in its own process group so a Ctrl-C to us reaches it only via us.
    setpgid(0, 0);
    execlp("rosmaster", "rosmaster", "--core", "-p", port.c_str(), "-w", "3", static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    int status;
    if (waitpid(child, &status, WNOHANG) == child) {
      message = "--start-master: rosmaster exited at once (is port " + port + " in use? is ros-core installed?)";
      child = 0;
      return false;
    }
    if (ros::master::check()) {
      std::fprintf(stderr, "[emulator] started a ROS master at %s (pid %d); it stops with the emulator\n", uri.c_str(),
                   int(child));
      return true;
    }
  }
  message = "--start-master: the master at " + uri + " did not answer within 10 s";
  stop_master(child);
  child = 0;
  return false;
}

void stop_master(pid_t child) {
  if (child <= 0) return;
  kill(child, SIGINT);
  for (int i = 0; i < 100; ++i) {
    int status;
    if (waitpid(child, &status, WNOHANG) == child) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
}

}  // namespace emu
