// Lockstep over UDP: the free-mode lockstep (lockstep.hpp) without ROS on its path.
//
// On /lockstep a client's cycle is a round trip of two ROS topics: /clock to the client (its
// receiving thread, the interpreter, its waiters woken), the ack back. In a free-mode run of the
// demonstrator that hold was about 0.9 ms a frame, nearly half of the run's wall time. Here the
// emulator tells a client its cycle is due in one datagram, when a frame is about to start at or
// past the client's next wake time, and the client acks in one datagram:
//
//   ack, client -> emulator, 96 bytes, little-endian:
//     u32 magic 0x41534c45 ("ELSA" as bytes)   u16 version = 1   u16 flags: bit 0 leaving
//     f64 done: the sim time of the cycle that has run (its commands sent)
//     f64 period: no frame starts at or after done + period until the next ack (as on /lockstep)
//     f64 wake_in: the client is told at the first frame at or after done + wake_in
//                  (0 < wake_in <= period; 0 means period): a client that wants every cycle but
//                  needs waiting for in only some of them wakes sooner than it holds
//     char name[64]: the client's name, NUL-padded (1 to 63 printable characters)
//   due, emulator -> client (to the address of its last ack), 16 bytes:
//     u32 magic 0x44534c45 ("ELSD")   u16 version = 1   u16 flags   f64 sim time of the frame
//     flags bit 0 "here": not a due, the answer to a client's first ack and, every half second
//     of wall time, to every client (paused, held by another client, or its next cycle far
//     off, it would hear nothing else): so that a client that hears nothing knows its acks
//     reach no one (a loopback address seen from another host, an emulator gone) and acks on
//     /lockstep instead
//
// Anything else is counted and dropped, with its sender and the reason on stderr (rate-limited):
// a bad datagram never stops a frame. The acks go into the same Lockstep as /lockstep's, so
// dropping a silent client, the waits' account and the events are the same for both transports.
#pragma once
#include <netinet/in.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "emulator/lockstep.hpp"

namespace emu::lockstep_udp {

constexpr std::uint32_t kAckMagic = 0x41534c45, kDueMagic = 0x44534c45;
constexpr std::uint16_t kVersion = 1, kFlagLeaving = 1, kFlagHere = 1;
constexpr std::size_t kAckSize = 96, kDueSize = 16, kNameSize = 64;
constexpr double kMaxPeriod = 3600.0;  // s of sim time; a longer "next cycle" is no cycle

struct Ack {
  std::string name;
  double done = 0, period = 0, wake_in = 0;
  bool leaving = false;
};

// Decodes and checks an ack; false with `why` naming what is wrong.
bool decode_ack(const void* data, std::size_t size, Ack& out, std::string& why);
std::vector<std::uint8_t> encode_ack(const Ack& a);  // for tests and C++ clients
std::vector<std::uint8_t> encode_due(double sim_time, std::uint16_t flags = 0);
bool decode_due(const void* data, std::size_t size, double& sim_time, std::uint16_t* flags = nullptr);

// The emulator's end: a socket, the clients' addresses, the dues sent. Sim thread only.
class Endpoint {
 public:
  // Binds `address:port` (port 0: any free one); throws std::runtime_error naming what failed.
  Endpoint(Lockstep& lockstep, const std::string& address, int port);
  ~Endpoint();
  Endpoint(const Endpoint&) = delete;
  Endpoint& operator=(const Endpoint&) = delete;

  int port() const { return port_; }

  // Reads every waiting ack into the lockstep (non-blocking), stamped with the steady clock.
  void take_acks();
  // Waits up to max_wait_s for a datagram, then takes the acks; true when one came.
  bool wait(double max_wait_s);
  // Tells every UDP client whose wake time the frame at `sim_time` reaches, once per ack (and
  // answers first acks, as keep_alive does).
  void tell_due(double sim_time);
  // Every half second of wall time, a "here" to every client; at once to those that joined.
  void keep_alive();
  // Whether `client` acks here (the pacer then waits on this socket rather than on ROS).
  bool has(const std::string& client) const { return peers_.count(client) > 0; }

  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t dues_sent() const { return dues_sent_; }

 private:
  Lockstep& lockstep_;
  int fd_ = -1;
  int port_ = 0;
  std::map<std::string, sockaddr_in> peers_;
  std::vector<std::string> woken_;   // kept between frames: no allocation per frame
  std::vector<std::string> joined_;  // first acks, to be answered
  bool send_to(const sockaddr_in& to, const std::vector<std::uint8_t>& b) const;
  void answer_joined();
  std::uint64_t dropped_ = 0, dues_sent_ = 0;
  double last_alive_ = 0;  // steady-clock s of the last keep_alive round
};

}  // namespace emu::lockstep_udp
