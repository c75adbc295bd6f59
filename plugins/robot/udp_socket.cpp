#include "udp_socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace emu::robot {

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSocket::bind(const std::string& address, int port) {
  const std::string where = address + ":" + std::to_string(port);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(std::uint16_t(port));
  if (::inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1)
    throw std::runtime_error("udp_address '" + address + "' is not an IPv4 address");
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("cannot open a UDP socket: " + std::string(std::strerror(errno)));
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("cannot bind UDP " + where + ": " + why);
  }
  const int on = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);  // the kernel's drop count with each datagram
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
}

std::vector<Datagram> UdpSocket::drain() {
  std::vector<Datagram> out;
  if (fd_ < 0) return out;
  std::uint8_t buf[2048];
  alignas(cmsghdr) std::uint8_t control[CMSG_SPACE(sizeof(std::uint32_t))];
  for (;;) {
    Datagram d;
    iovec iov{buf, sizeof buf};
    msghdr msg{};
    msg.msg_name = &d.from;
    msg.msg_namelen = sizeof d.from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    // MSG_TRUNC: the real size is returned even when it did not fit, so oversize is seen.
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_TRUNC);
    if (n < 0) break;  // EAGAIN: nothing more (other errors: nothing to read either)
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t count;
        std::memcpy(&count, CMSG_DATA(c), sizeof count);
        kernel_drops_ += std::uint32_t(count - kernel_counter_);  // modulo 2^32, as the kernel counts
        kernel_counter_ = count;
      }
    d.truncated = size_t(n) > sizeof buf;
    d.data.assign(buf, buf + std::min(size_t(n), sizeof buf));
    if (d.truncated) d.data.resize(size_t(n) > 65535 ? 65535 : size_t(n));  // size kept for the check
    out.push_back(std::move(d));
  }
  return out;
}

void UdpSocket::send(const sockaddr_in& to, const std::uint8_t* data, size_t size) {
  if (fd_ < 0) return;
  if (::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) < 0) ++send_errors_;
}

std::string address_str(const sockaddr_in& a) {
  char ip[INET_ADDRSTRLEN] = {0};
  ::inet_ntop(AF_INET, &a.sin_addr, ip, sizeof ip);
  return std::string(ip) + ":" + std::to_string(ntohs(a.sin_port));
}

bool same_address(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

}  // namespace emu::robot
