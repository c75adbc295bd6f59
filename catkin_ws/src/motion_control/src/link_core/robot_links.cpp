#include "robot_links.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace link_core {
namespace {

constexpr int kBatch = 64;               // datagrams a recvmmsg reads at most
constexpr int kReceiveBuffer = 1 << 20;  // bytes asked for: every robot's answer to a cycle fits

double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::uint64_t key(const sockaddr_in& a) { return (std::uint64_t(a.sin_addr.s_addr) << 16) | a.sin_port; }

std::string where(int robot, const RobotAddress& r) {
  const std::string name = r.name.empty() ? "robot " + std::to_string(robot) : r.name;
  return name + " (" + r.host + ":" + std::to_string(r.port) + ")";
}

sockaddr_in resolve(int robot, const RobotAddress& r) {
  if (r.port < 1 || r.port > 65535) throw std::invalid_argument(where(robot, r) + ": the port must be within 1..65535");
  if (r.joints < 1 || r.joints > udp::kMaxJoints)
    throw std::invalid_argument(where(robot, r) + ": " + std::to_string(r.joints) +
                                " joints; the protocol carries 1 to " + std::to_string(udp::kMaxJoints));
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(r.host.c_str(), nullptr, &hints, &found);
  if (rc != 0 || !found)
    throw std::invalid_argument(where(robot, r) + ": cannot resolve the host: " + ::gai_strerror(rc));
  sockaddr_in a{};
  std::memcpy(&a, found->ai_addr, sizeof a);
  ::freeaddrinfo(found);
  a.sin_port = htons(std::uint16_t(r.port));
  return a;
}

}  // namespace

RobotLinks::RobotLinks(const std::vector<RobotAddress>& robots, bool timed) : timed_(timed) {
  links_.resize(robots.size());
  for (size_t i = 0; i < robots.size(); ++i) {
    Link& l = links_[i];
    l.address = resolve(int(i), robots[i]);
    l.joints = robots[i].joints;
    const auto [at, fresh] = by_address_.emplace(key(l.address), int(i));
    if (!fresh)
      throw std::invalid_argument(where(int(i), robots[i]) + ": the same robot address as " +
                                  where(at->second, robots[at->second]) + " (two arms cannot command one robot)");
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  const int size = kReceiveBuffer, on = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);  // capped by net.core.rmem_max
  ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
}

RobotLinks::~RobotLinks() { close(); }

void RobotLinks::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::vector<std::uint32_t> RobotLinks::send(const std::vector<int>& robots, const std::vector<const double*>& targets) {
  if (robots.size() != targets.size()) throw std::invalid_argument("send: as many target rows as robots");
  if (fd_ < 0) throw std::runtime_error("send: the links are closed");
  const size_t n = robots.size();
  if (packets_.size() < n) {
    packets_.resize(n);
    iov_.resize(n);
    msgs_.resize(n);
  }
  auto& packets = packets_;
  auto& iov = iov_;
  auto& msgs = msgs_;
  std::vector<std::uint32_t> seqs(n);
  const double t = now_s();
  for (size_t k = 0; k < n; ++k) {
    Link& l = links_.at(robots[k]);
    udp::Command c;
    c.joints = std::uint16_t(l.joints);
    c.seq = ++l.seq;  // modulo 2^32, as the robot counts
    for (int j = 0; j < l.joints; ++j) c.target[j] = targets[k][j];
    udp::encode(c, packets[k]);
    Sent& s = l.recent[c.seq % kRecent];
    s.seq = c.seq;
    s.used = true;
    s.timed = timed_;
    s.at = t;
    s.known_sim_time = l.has_state ? l.state.sim_time : std::nan("");
    s.targets = c.target;
    seqs[k] = c.seq;
    iov[k] = {packets[k].data(), packets[k].size()};
    msgs[k] = {};
    msgs[k].msg_hdr.msg_name = &l.address;
    msgs[k].msg_hdr.msg_namelen = sizeof l.address;
    msgs[k].msg_hdr.msg_iov = &iov[k];
    msgs[k].msg_hdr.msg_iovlen = 1;
  }
  // sendmmsg stops at the first datagram that fails: count it against its robot, go on after it
  size_t done = 0;
  while (done < n) {
    const int sent = ::sendmmsg(fd_, msgs.data() + done, unsigned(n - done), 0);
    if (sent < 0) {
      if (errno == EINTR) continue;
      ++links_[robots[done]].counters.send_errors;
      ++done;
      continue;
    }
    for (int k = 0; k < sent; ++k) ++links_[robots[done + k]].counters.sent;
    done += size_t(sent);
  }
  return seqs;
}

bool RobotLinks::arrived(Link& l, int robot, const udp::State& s, double now) {
  bool finite = std::isfinite(s.sim_time);
  for (int j = 0; j < s.joints; ++j) finite = finite && std::isfinite(s.position[j]) && std::isfinite(s.velocity[j]);
  if (s.joints != l.joints || !finite) {
    ++l.counters.bad;
    return false;
  }
  ++l.counters.received;
  if (l.has_state) {
    const std::int64_t behind = std::int64_t(l.state.seq) - std::int64_t(s.seq);
    if ((0 < behind && behind < kRestartGap) || behind == 0) {  // overtaken on the way, or a duplicate
      ++l.counters.stale;
      return false;
    }
  }
  l.state = s;
  l.has_state = l.untaken = true;
  Sent& c = l.recent[s.applied_seq % kRecent];
  if (c.timed && c.used && c.seq == s.applied_seq) {
    timings_.push_back({robot, now - c.at, s.sim_time - c.known_sim_time});
    c.timed = false;  // a command is timed once, by the first state that applied it
  }
  return true;
}

bool RobotLinks::receive() {
  bool newer = false;
  const double t = now_s();
  reader_.drain(fd_, [&](const sockaddr_in& from, const std::uint8_t* data, size_t size) {
    const auto robot = by_address_.find(key(from));
    if (robot == by_address_.end()) {
      ++strangers_;
      return;
    }
    Link& l = links_[robot->second];
    udp::State s;
    std::string why;
    if (!udp::decode(data, size, s, why)) {  // a cut one has its real size: refused as oversized
      ++l.counters.bad;
      return;
    }
    newer = arrived(l, robot->second, s, t) || newer;
  });
  return newer;
}

std::vector<Answer> RobotLinks::take() {
  receive();
  std::vector<Answer> out;
  for (size_t i = 0; i < links_.size(); ++i) {
    Link& l = links_[i];
    if (!l.untaken) continue;
    l.untaken = false;
    Answer a;
    a.robot = int(i);
    a.mode = l.state.mode;
    a.clamped = l.state.flags & 1u;
    const Sent& c = l.recent[l.state.applied_seq % kRecent];
    if (c.used && c.seq == l.state.applied_seq) {
      double lag = -1;
      for (int j = 0; j < l.joints; ++j) {
        const double e = std::abs(l.state.position[j] - c.targets[j]);
        if (e > lag) lag = e, a.lag_joint = j;
      }
      a.lag = lag;
    }
    out.push_back(a);
  }
  return out;
}

const udp::State* RobotLinks::state(int robot) const {
  const Link& l = links_.at(robot);
  return l.has_state ? &l.state : nullptr;
}

std::optional<bool> RobotLinks::answered() const {
  bool any = false;
  for (const Link& l : links_) {
    if (!l.has_state || std::uint32_t(l.seq - l.state.applied_seq) > 1) continue;  // not streaming
    any = true;
    if (l.state.applied_seq != l.seq) return false;
  }
  if (!any) return std::nullopt;
  return true;
}

std::vector<Timing> RobotLinks::take_timings() {
  std::vector<Timing> out;
  out.swap(timings_);
  return out;
}

}  // namespace link_core
