// A non-blocking UDP socket for the low-level controller: bound to one address and port, read
// out completely once a frame, replies sent to whoever sent the command.
#pragma once
#include <netinet/in.h>

#include <cstdint>
#include <string>
#include <vector>

#include "udp_batch.hpp"

namespace emu::robot {

struct Datagram {
  sockaddr_in from{};
  std::vector<std::uint8_t> data;
  bool truncated = false;  // it was bigger than the buffer
};

class UdpSocket {
 public:
  UdpSocket() = default;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();
  // Throws std::runtime_error saying what failed (address, port in use).
  void bind(const std::string& address, int port);
  bool open() const { return fd_ >= 0; }
  int port() const { return port_; }
  // Every datagram waiting now (never blocks), read in batches (recvmmsg: one system call a
  // frame for a robot that got one command, where a recvmsg loop took two). Valid until the
  // next drain; the datagrams' buffers are kept from frame to frame, so nothing is allocated.
  struct Received {
    const Datagram* first;
    const Datagram* last;
    const Datagram* begin() const { return first; }
    const Datagram* end() const { return last; }
    size_t size() const { return size_t(last - first); }
  };
  Received drain();
  void send(const sockaddr_in& to, const std::uint8_t* data, size_t size);
  std::uint64_t send_errors() const { return send_errors_; }
  // Datagrams the kernel dropped because the socket's receive buffer was full (SO_RXQ_OVFL),
  // so far: a burst between two frames loses packets before the emulator sees them.
  std::uint64_t kernel_drops() const { return reader_.kernel_drops(); }

 private:
  int fd_ = -1;
  int port_ = 0;
  std::uint64_t send_errors_ = 0;
  udp::BatchReader reader_;
  std::vector<Datagram> got_;  // the last drain's datagrams (got_count_ of them), reused
  size_t got_count_ = 0;
};

std::string address_str(const sockaddr_in& a);
bool same_address(const sockaddr_in& a, const sockaddr_in& b);

}  // namespace emu::robot
