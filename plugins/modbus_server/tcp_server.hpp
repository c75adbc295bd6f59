// The Modbus TCP server: its own thread, any number of clients, answering from an image of the
// mapped points that the sim thread refreshes once a frame, and queueing what clients write for
// the sim thread to apply. It never calls a device: the sim thread owns them.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "point_map.hpp"

typedef struct _modbus modbus_t;
typedef struct _modbus_mapping_t modbus_mapping_t;

namespace modbus_server {

struct Write {
  std::size_t point;  // index into the map
  double value;
};

struct Counters {
  std::atomic<std::uint64_t> requests{0}, exceptions{0}, malformed{0}, connections{0};
  std::atomic<int> clients{0};
};

class TcpServer {
 public:
  // Binds address:port at once (a ConfigError-worthy message in `why` if it cannot) and serves
  // from a thread until destroyed. `specs[i]` is the declaration of `map[i]`'s point.
  TcpServer(std::vector<MappedPoint> map, std::vector<const emu::IoPointSpec*> specs);
  ~TcpServer();
  bool start(const std::string& address, int port, std::string& why);

  // Sim thread: the points' values now (values[i] for map[i]), of which only `changed` (indices)
  // differ from the last call; returns how many of those saturated.
  std::size_t publish(const std::vector<double>& values, const std::vector<std::size_t>& changed);
  // Sim thread: what clients wrote since the last call, in order.
  std::vector<Write> take_writes();
  void clear_writes();
  const Counters& counters() const { return counters_; }

 private:
  void serve();
  void handle(modbus_t* ctx, const std::uint8_t* req, int length);
  // the exception code for this request, 0 when it may be answered
  int check(const std::uint8_t* req, int header, int length) const;
  void queue_writes(const std::uint8_t* req, int header);

  std::vector<MappedPoint> map_;
  std::vector<const emu::IoPointSpec*> specs_;
  std::vector<int> index_[kTables];  // address -> map entry, -1: not mapped
  modbus_t* ctx_ = nullptr;
  modbus_mapping_t* image_ = nullptr;
  int listen_fd_ = -1;
  std::mutex m_;  // guards image_ and writes_; held for microseconds by either side
  std::vector<Write> writes_;
  Counters counters_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace modbus_server
