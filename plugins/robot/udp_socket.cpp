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

UdpSocket::Received UdpSocket::drain() {
  got_count_ = 0;
  reader_.drain(fd_, [this](const sockaddr_in& from, const std::uint8_t* data, size_t size) {
    if (got_count_ == got_.size()) got_.emplace_back();
    Datagram& d = got_[got_count_++];  // its buffer kept from the frames before
    d.from = from;
    d.truncated = size > udp::BatchReader::kBuffer;
    d.data.assign(data, data + std::min(size, udp::BatchReader::kBuffer));
    if (d.truncated) d.data.resize(size > 65535 ? 65535 : size);  // size kept for the check
  });
  return {got_.data(), got_.data() + got_count_};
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
