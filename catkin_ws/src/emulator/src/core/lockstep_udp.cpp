#include "emulator/lockstep_udp.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace emu::lockstep_udp {
namespace {

// little-endian on the wire whatever the host's order
void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = std::uint8_t(v);
  p[1] = std::uint8_t(v >> 8);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t(v >> (8 * i));
}
void put_f64(std::uint8_t* p, double d) {
  std::uint64_t v;
  std::memcpy(&v, &d, 8);
  for (int i = 0; i < 8; ++i) p[i] = std::uint8_t(v >> (8 * i));
}
std::uint16_t get_u16(const std::uint8_t* p) { return std::uint16_t(p[0] | (p[1] << 8)); }
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(p[i]) << (8 * i);
  return v;
}
double get_f64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t(p[i]) << (8 * i);
  double d;
  std::memcpy(&d, &v, 8);
  return d;
}

double steady_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::string address_text(const sockaddr_in& a) {
  char buf[INET_ADDRSTRLEN] = "?";
  inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

}  // namespace

bool decode_ack(const void* data, std::size_t size, Ack& out, std::string& why) {
  if (size != kAckSize) {
    why = "an ack is " + std::to_string(kAckSize) + " bytes, this one " + std::to_string(size);
    return false;
  }
  const auto* p = static_cast<const std::uint8_t*>(data);
  if (get_u32(p) != kAckMagic) return why = "not a lockstep ack (bad magic)", false;
  if (get_u16(p + 4) != kVersion) return why = "version " + std::to_string(get_u16(p + 4)) + ", expected 1", false;
  const std::uint16_t flags = get_u16(p + 6);
  if (flags & ~kFlagLeaving) return why = "unknown flags " + std::to_string(flags), false;
  out.leaving = flags & kFlagLeaving;
  out.done = get_f64(p + 8);
  out.period = get_f64(p + 16);
  out.wake_in = get_f64(p + 24);
  const char* name = reinterpret_cast<const char*>(p + 32);
  const std::size_t n = strnlen(name, kNameSize);
  if (n == 0 || n == kNameSize) return why = "the client's name is empty or not NUL-terminated within 64 bytes", false;
  for (std::size_t i = 0; i < n; ++i)
    if (name[i] < 0x21 || name[i] > 0x7e) return why = "the client's name has a byte outside printable ASCII", false;
  out.name.assign(name, n);
  if (out.leaving) return true;  // a leaving client's times are not read
  if (!std::isfinite(out.done) || out.done < 0) return why = out.name + ": done is not a sim time >= 0", false;
  if (!(out.period > 0 && out.period <= kMaxPeriod))
    return why = out.name + ": period " + std::to_string(out.period) + " is outside (0, 3600] s", false;
  if (!(out.wake_in >= 0 && out.wake_in <= out.period))
    return why = out.name + ": wake_in is outside [0, period]", false;
  return true;
}

std::vector<std::uint8_t> encode_ack(const Ack& a) {
  std::vector<std::uint8_t> b(kAckSize, 0);
  put_u32(&b[0], kAckMagic);
  put_u16(&b[4], kVersion);
  put_u16(&b[6], a.leaving ? kFlagLeaving : 0);
  put_f64(&b[8], a.done);
  put_f64(&b[16], a.period);
  put_f64(&b[24], a.wake_in);
  std::memcpy(&b[32], a.name.data(), std::min(a.name.size(), kNameSize - 1));
  return b;
}

std::vector<std::uint8_t> encode_due(double sim_time, std::uint16_t flags) {
  std::vector<std::uint8_t> b(kDueSize, 0);
  put_u32(&b[0], kDueMagic);
  put_u16(&b[4], kVersion);
  put_u16(&b[6], flags);
  put_f64(&b[8], sim_time);
  return b;
}

bool decode_due(const void* data, std::size_t size, double& sim_time, std::uint16_t* flags) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  if (size != kDueSize || get_u32(p) != kDueMagic || get_u16(p + 4) != kVersion) return false;
  if (flags) *flags = get_u16(p + 6);
  sim_time = get_f64(p + 8);
  return std::isfinite(sim_time);
}

Endpoint::Endpoint(Lockstep& lockstep, const std::string& address, int port) : lockstep_(lockstep) {
  if (port < 0 || port > 65535) throw std::runtime_error("lockstep port " + std::to_string(port) + " is not 0-65535");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(std::uint16_t(port));
  if (inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1)
    throw std::runtime_error("lockstep address '" + address + "' is not an IPv4 address");
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("lockstep socket: ") + std::strerror(errno));
  if (bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = std::strerror(errno);
    close(fd_);
    throw std::runtime_error("lockstep: cannot bind " + address + ":" + std::to_string(port) + ": " + why);
  }
  socklen_t len = sizeof a;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

Endpoint::~Endpoint() {
  if (fd_ >= 0) close(fd_);
}

void Endpoint::take_acks() {
  std::uint8_t buf[kAckSize + 1];  // one more: a longer datagram is seen to be longer
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = recvfrom(fd_, buf, sizeof buf, MSG_TRUNC, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;  // EAGAIN: none left (an ICMP error for a due sent to a client gone: nothing to read either)
    }
    Ack a;
    std::string why;
    if (!decode_ack(buf, std::size_t(n), a, why)) {
      if (++dropped_ <= 10 || dropped_ % 1000 == 0)
        std::fprintf(stderr, "[emulator] lockstep: datagram from %s dropped (%llu so far): %s\n",
                     address_text(from).c_str(), static_cast<unsigned long long>(dropped_), why.c_str());
      continue;
    }
    if (a.leaving) {
      peers_.erase(a.name);
    } else {
      auto [it, joined] = peers_.insert_or_assign(a.name, from);  // a restarted client acks from its new address
      if (joined) joined_.push_back(a.name);
    }
    lockstep_.ack(a.name, a.done, a.period, a.leaving, steady_s(), a.wake_in);
  }
}

bool Endpoint::send_to(const sockaddr_in& to, const std::vector<std::uint8_t>& b) const {
  // a client gone (ICMP unreachable) or a full buffer: it is dropped when silent, as on ROS
  return sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) == ssize_t(b.size());
}

void Endpoint::answer_joined() {
  if (joined_.empty()) return;
  const auto here = encode_due(0.0, kFlagHere);
  for (const auto& name : joined_)
    if (auto it = peers_.find(name); it != peers_.end()) send_to(it->second, here);
  joined_.clear();
}

void Endpoint::keep_alive() {
  answer_joined();
  const double now = steady_s();
  if (now - last_alive_ < 0.5) return;
  last_alive_ = now;
  const auto here = encode_due(0.0, kFlagHere);
  for (const auto& [name, to] : peers_) send_to(to, here);
}

bool Endpoint::wait(double max_wait_s) {
  pollfd p{fd_, POLLIN, 0};
  const int ms = int(std::ceil(std::max(0.0, max_wait_s) * 1000));
  const bool got = poll(&p, 1, ms) > 0 && (p.revents & POLLIN);
  take_acks();
  return got;
}

void Endpoint::tell_due(double sim_time) {
  answer_joined();
  lockstep_.take_woken(sim_time, woken_);
  if (woken_.empty()) return;
  const auto due = encode_due(sim_time);
  for (const auto& name : woken_)  // a /lockstep client is not here: its cycle runs on /clock
    if (auto it = peers_.find(name); it != peers_.end() && send_to(it->second, due)) ++dues_sent_;
}

}  // namespace emu::lockstep_udp
