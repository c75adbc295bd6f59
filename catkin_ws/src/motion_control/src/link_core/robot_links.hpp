// The motion controller's UDP links to all its robots through one socket: every cycle's
// commands go out in one sendmmsg and the answers come in through recvmmsg, instead of a
// socket, two system calls and a Python exception per robot per cycle (at 50 arms those were
// most of the controller's time). The wire format is the robot's own codec
// (plugins/robot/udp_protocol.hpp), compiled in here too, so the two ends cannot drift apart.
//
// The same behaviour as the Python reference, motion_control.robot_links.UdpLinks (one
// connected socket per robot), which the tests hold this to: the newest state per robot, states
// overtaken on the way counted as stale, malformed ones as bad, the lag of every answer against
// the command it answers, and whether each robot has answered the last command.
#pragma once
#include <netinet/in.h>
#include <sys/socket.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "udp_batch.hpp"
#include "udp_protocol.hpp"

namespace link_core {

namespace udp = emu::robot::udp;

struct RobotAddress {
  std::string name;  // for errors: the arm's name, or empty ("robot <index>")
  std::string host;
  int port = 0;
  int joints = 0;
};

// What take() reports for a robot with a newer state: the state's mode, whether the robot
// clamped a target, and (when the command it answers is among the last kRecent sent) how far
// the measured joints are from that command's targets, and at which joint the most.
struct Answer {
  int robot = 0;
  udp::Mode mode = udp::Mode::Idle;
  bool clamped = false;
  std::optional<double> lag;
  int lag_joint = 0;
};

// One answered command's timing, for a benchmark: wall seconds from its send to the arrival of
// the state that applied it, and the sim time from the newest state known when it was sent to
// that state (NaN when none was known).
struct Timing {
  int robot = 0;
  double seconds = 0;
  double sim_advance = 0;
};

struct LinkCounters {
  std::uint64_t sent = 0, received = 0, bad = 0, stale = 0, send_errors = 0;
};

class RobotLinks {
 public:
  static constexpr int kRecent = 64;                 // commands remembered per robot, for the answers' lag
  static constexpr std::int64_t kRestartGap = 1000;  // a state this far behind: the robot restarted

  // Throws std::invalid_argument naming the robot (bad host, port, joint count, an address
  // given twice) and std::runtime_error when the socket cannot be made.
  RobotLinks(const std::vector<RobotAddress>& robots, bool timed);
  ~RobotLinks();
  RobotLinks(const RobotLinks&) = delete;
  RobotLinks& operator=(const RobotLinks&) = delete;

  void close();  // sends and reads nothing more
  int size() const { return int(links_.size()); }
  int fd() const { return fd_; }
  int joints(int robot) const { return links_.at(robot).joints; }

  // Sends robots[k] the targets at targets[k] (joints(robot) values each), all in one call;
  // returns each command's sequence number. A send that fails is counted, and the cycle after
  // sends again.
  std::vector<std::uint32_t> send(const std::vector<int>& robots, const std::vector<const double*>& targets);
  // Reads every state waiting now; true when a robot's state is newer than the one it had.
  bool receive();
  // The robots whose newest state has not been taken yet (reading what waits first).
  std::vector<Answer> take();

  const udp::State* state(int robot) const;
  std::uint32_t seq(int robot) const { return links_.at(robot).seq; }
  // Whether every robot that answers has applied the last command sent to it; nullopt when no
  // robot answers. A robot answers while it has applied the last command or the one before.
  std::optional<bool> answered() const;
  const LinkCounters& counters(int robot) const { return links_.at(robot).counters; }
  std::uint64_t strangers() const { return strangers_; }                 // datagrams from no robot of ours
  std::uint64_t kernel_drops() const { return reader_.kernel_drops(); }  // lost to a full receive buffer
  std::vector<Timing> take_timings();

 private:
  struct Sent {
    std::uint32_t seq = 0;
    bool used = false, timed = false;
    double at = 0, known_sim_time = 0;
    std::array<double, udp::kMaxJoints> targets{};
  };
  struct Link {
    sockaddr_in address{};
    int joints = 0;
    std::uint32_t seq = 0;
    bool has_state = false, untaken = false;
    udp::State state;
    std::array<Sent, kRecent> recent;
    LinkCounters counters;
  };

  // Keeps s as the robot's newest state unless it is malformed, non-finite or overtaken.
  bool arrived(Link& link, int robot, const udp::State& s, double now);

  std::vector<Link> links_;
  std::unordered_map<std::uint64_t, int> by_address_;
  int fd_ = -1;
  bool timed_ = false;
  udp::BatchReader reader_;
  std::uint64_t strangers_ = 0;
  std::vector<Timing> timings_;
  // a cycle's datagrams, kept from cycle to cycle: send allocates only the seqs it returns
  std::vector<std::array<std::uint8_t, udp::kCommandSize>> packets_;
  std::vector<iovec> iov_;
  std::vector<mmsghdr> msgs_;
};

}  // namespace link_core
