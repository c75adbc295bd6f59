// Every datagram waiting on a non-blocking UDP socket, read in batches (recvmmsg: one system
// call for a frame's or a cycle's datagrams, where a recvmsg loop took one each and one more to
// find the socket empty), and how many the kernel dropped for a full buffer (SO_RXQ_OVFL,
// which the socket must have switched on). Both ends of the robot's wire read with it: the
// emulated robot (udp_socket.cpp) and motion control's links (motion_control/src/link_core).
#pragma once
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace emu::robot::udp {

class BatchReader {
 public:
  static constexpr int kBatch = 16;        // datagrams a call reads at most; more take more calls
  static constexpr size_t kBuffer = 2048;  // bytes kept of each (the protocol's are 80 and 168)

  // Calls on(from, data, size) for each datagram waiting on fd, in arrival order; `size` is the
  // datagram's real size, more than kBuffer when it was cut (then kBuffer bytes are at data).
  template <class On>
  void drain(int fd, On&& on) {
    static thread_local std::uint8_t bufs[kBatch][kBuffer];  // a thread drains one socket at a time
    while (fd >= 0) {
      sockaddr_in from[kBatch];
      iovec iov[kBatch];
      mmsghdr msgs[kBatch];
      alignas(cmsghdr) std::uint8_t control[kBatch][CMSG_SPACE(sizeof(std::uint32_t))];
      for (int k = 0; k < kBatch; ++k) {
        iov[k] = {bufs[k], kBuffer};
        msgs[k] = {};
        msgs[k].msg_hdr.msg_name = &from[k];
        msgs[k].msg_hdr.msg_namelen = sizeof from[k];
        msgs[k].msg_hdr.msg_iov = &iov[k];
        msgs[k].msg_hdr.msg_iovlen = 1;
        msgs[k].msg_hdr.msg_control = control[k];
        msgs[k].msg_hdr.msg_controllen = sizeof control[k];
      }
      // MSG_TRUNC: the real size is returned even when it did not fit, so oversize is seen.
      const int n = ::recvmmsg(fd, msgs, kBatch, MSG_DONTWAIT | MSG_TRUNC, nullptr);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return;  // EAGAIN: nothing more (other errors: nothing to read either)
      for (int k = 0; k < n; ++k) {
        count_drops(msgs[k].msg_hdr);
        on(static_cast<const sockaddr_in&>(from[k]), static_cast<const std::uint8_t*>(bufs[k]),
           static_cast<size_t>(msgs[k].msg_len));
      }
      if (n < kBatch) return;
    }
  }

  std::uint64_t kernel_drops() const { return kernel_drops_; }

 private:
  void count_drops(msghdr& h) {
    for (cmsghdr* c = CMSG_FIRSTHDR(&h); c; c = CMSG_NXTHDR(&h, c))
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t count;
        std::memcpy(&count, CMSG_DATA(c), sizeof count);
        kernel_drops_ += std::uint32_t(count - kernel_counter_);  // modulo 2^32, as the kernel counts
        kernel_counter_ = count;
      }
  }

  std::uint64_t kernel_drops_ = 0;
  std::uint32_t kernel_counter_ = 0;  // the kernel's own count (32 bits, wraps)
};

}  // namespace emu::robot::udp
