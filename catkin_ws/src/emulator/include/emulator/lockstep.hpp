// Lockstep: free mode that waits for the controllers that ask to be waited for.
//
// Free mode runs frames as fast as the CPU allows; controllers paced by sim time (/clock) would
// fall behind it (an arm's watchdog would trip, a path follower would overshoot). A controller in
// lockstep acks after each of its cycles: "my work for sim time `done` is sent; my next cycle is
// at done + period". The emulator then starts no frame at or after the earliest such next cycle
// until that client acks again: each client wakes for every one of its cycles less than a frame
// late (as in realtime), however long it computed. A client that has not acked for `drop_after_s` of wall time is
// dropped (a killed or hung controller must not freeze the plant); its next ack makes it a client again.
#pragma once
#include <condition_variable>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace emu {

class Lockstep {
 public:
  explicit Lockstep(double drop_after_s = 5.0) : drop_after_s_(drop_after_s) {}

  // From any thread (the ROS bridge's control thread). A NaN, negative or zero period is refused
  // (returns false): a client is waited for until done + period, so it needs a period. A client
  // that is told when its cycle is due (lockstep_udp.hpp) wakes at done + wake_in (0: period).
  bool ack(const std::string& client, double done, double period, bool leaving, double wall_now, double wake_in = 0);

  // The clients whose wake time the frame at `sim_time` reaches and who were not told since
  // their last ack, into `out` (cleared first); each is then counted as told. Sim thread.
  void take_woken(double sim_time, std::vector<std::string>& out);

  // What happened to the clients since the last call: joined, left, dropped (for the event log).
  struct Change {
    std::string client, what;  // what: "joined", "left", "dropped"
  };

  // The sim time from which no frame may start (+inf with no clients), and in `holder` the client
  // whose next cycle it is. Drops clients silent for longer than drop_after_s. Sim thread.
  double horizon(double wall_now, std::vector<Change>* changes = nullptr, std::string* holder = nullptr);

  // Where a free-mode run's wall time goes: the frames waited `seconds` for this client (its next
  // cycle held the horizon) and `frames` of them waited for it at least once. The pacer charges.
  struct Waited {
    double seconds = 0;
    std::uint64_t frames = 0;
  };
  void charge(const std::string& client, double seconds, bool new_frame);
  std::map<std::string, Waited> waited() const;

  // Waits for an ack (or `max_wait_s`); true when one came.
  bool wait_for_ack(double max_wait_s);

  std::size_t clients() const;

 private:
  struct Client {
    double until = 0;      // the client's next cycle: frames may not end later than this
    double wake = 0;       // when it is to be told its cycle is due (UDP clients)
    bool told = false;     // told since its last ack
    double last_wall = 0;  // wall time of its last ack
  };
  double drop_after_s_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::map<std::string, Client> clients_;
  std::map<std::string, Waited> waited_;  // kept for clients that left: the run's whole account
  std::vector<Change> changes_;
  std::uint64_t acks_ = 0;
};

}  // namespace emu
