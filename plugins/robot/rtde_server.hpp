// An arm's RTDE server: its own thread, any number of clients, each with its protocol version,
// output recipes (sent at their frequency in sim time, from the snapshot the sim thread hands
// over once a frame) and input recipes (their data packages queued for the sim thread). It
// never calls the device: the sim thread owns it.
#pragma once
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "rtde_protocol.hpp"

namespace emu::robot::rtde {

// A client's input data package, checked, for the sim thread to apply.
struct InputPackage {
  Recipe recipe;
  std::vector<double> values;
};

// What happened on the server, for the device's event log.
struct Note {
  std::string event;  // rtde_client, rtde_client_gone, bad_command
  std::string client, why;
};

class Server {
 public:
  ~Server();
  // Binds address:port and serves from a thread; false (with why) when it cannot.
  bool start(const std::string& address, int port, std::string& why);

  // Sim thread, once a frame: the controller's state now. Only worth making while a client is
  // started (`streaming`): a frame with nobody to send to costs the arm nothing.
  void publish(const ArmSnapshot& s, const ControllerOutputs& o);
  bool streaming() const { return streaming_ > 0; }
  // Sim thread: what clients wrote since the last call, in order, and what happened.
  std::vector<InputPackage> take_inputs();
  std::vector<Note> take_notes();
  int clients() const { return clients_; }
  std::uint64_t refused() const { return refused_; }

 private:
  struct Session;
  void serve();
  void handle(Session& s, const Package& p, std::vector<Session>& all);
  void send_due(Session& s);
  void note(const std::string& event, const Session& s, const std::string& why = "");
  void reply(Session& s, std::uint8_t type, const Writer& w);
  void text(Session& s, const std::string& message);

  int listen_fd_ = -1, wake_fd_ = -1;
  std::mutex m_;  // guards snapshot_, outputs_, frame_, inputs_, notes_
  ArmSnapshot snapshot_;
  ControllerOutputs outputs_;
  std::uint64_t frame_ = 0;
  std::vector<InputPackage> inputs_;
  std::vector<Note> notes_;
  std::atomic<int> clients_{0}, streaming_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace emu::robot::rtde
