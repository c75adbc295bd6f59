// The power-and-free line without ROS: a chain drive that moves the trolleys subscribed to it,
// stops whose beams block them, presence zones, and switches routed by diverters. Trolleys are
// the paper's unexposed controllers: a trolley whose collision volume (its interval along the
// track) runs into an inserted beam or into the rear of a stationary trolley unsubscribes from
// the chain's motion updates, and resubscribes when that interference clears. A resubscribed
// trolley moves again when the next pusher dog of the chain reaches it, as on a real
// power-and-free chain: that is what spaces released trolleys by the dog pitch.
#pragma once
#include <deque>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "emulator/event_log.hpp"
#include "track.hpp"

namespace pnf {

using EventFn = std::function<void(const std::string& what, const emu::JsonFields& fields)>;

struct Trolley {
  std::string name;
  int seg = 0;
  double s = 0;       // front of its collision volume, along `seg`
  int prev_seg = -1;  // where its rear may still be
  bool subscribed = true;
  double wait = 0;         // chain travel until a dog engages it (after a resubscribe)
  std::string blocked_by;  // "stop NAME" or "trolley NAME" while unsubscribed
  bool moved = false;      // in the last step
};

struct Stop {
  std::string name;
  int seg = 0;
  double at = 0;
  bool inserted = false;
  bool pending_insert = false;  // asked in while a trolley straddled the beam: drops in behind it
  int held = -1;                // trolley blocked by this beam
  int releasing = -1;           // trolley let through by release_one, until it is fully past
  bool released_seen = false;   // the zone has seen the released trolley
  bool beam_returning = false;  // the released trolley's rear is past: the beam drops in behind it
  int zone = -1;                // the presence zone that says "fully past"
  bool jammed = false;          // a fault: commands are taken, the beam stays where it is
  unsigned releases = 0;
  bool changed = true;
  EventFn emit;
};

struct Zone {
  std::string name;
  int seg = 0;
  double from = 0, to = 0;
  bool occupied = false;
  std::vector<int> inside;  // trolleys overlapping it
  bool changed = true;
  EventFn emit;
};

struct Diverter {
  std::string name;
  int seg = 0;
  int route = 0;  // index into the segment's successors
  EventFn emit;
};

struct Result {
  bool ok;
  std::string message;
};

class Line {
 public:
  Line(Network net, double trolley_length, double dog_pitch);

  int add_trolley(const std::string& name, int seg, double front);  // throws TrackError on overlap
  int add_stop(const std::string& name, int seg, double at, EventFn emit);
  int add_zone(const std::string& name, int seg, double from, double length, EventFn emit);
  int add_diverter(const std::string& name, int seg, EventFn emit);
  void set_trolley_events(EventFn emit) { trolley_emit_ = std::move(emit); }
  void link_zone(int stop, int zone) { stops_.at(stop).zone = zone, initial_stops_.at(stop).zone = zone; }
  int find_zone(const std::string& name) const;  // -1 if none

  // Back to the state the line was built in (every trolley where add_trolley put it, stops,
  // zones and diverters as added, the chain at travel 0); what configure did after adding (a
  // stop blocked at start, a route) is for their devices to do again.
  void reset();
  void reset_stop(int i) { stops_.at(i) = initial_stops_.at(i); }
  void reset_zone(int i) { zones_.at(i) = initial_zones_.at(i); }
  void reset_diverter(int i) { diverters_.at(i) = initial_diverters_.at(i); }
  // A fault of a stop's actuator: block and release_one are accepted, the beam does not move.
  void jam(int stop, bool jammed) { stops_.at(stop).jammed = jammed; }

  Result set_speed(double v);
  double speed() const { return speed_; }
  Result block(int stop, bool insert);
  Result release_one(int stop);
  Result set_route(int diverter, const std::string& next_segment);

  // One frame: the chain advances speed * dt; trolleys move, block, resubscribe; zones and stop
  // sequences follow.
  void step(double dt);

  const Network& network() const { return net_; }
  const std::vector<Trolley>& trolleys() const { return trolleys_; }
  const Trolley& trolley(int i) const { return trolleys_.at(i); }
  Stop& stop(int i) { return stops_.at(i); }
  Zone& zone(int i) { return zones_.at(i); }
  const Diverter& diverter(int i) const { return diverters_.at(i); }
  double trolley_length() const { return length_; }
  double chain_travel() const { return chain_s_; }
  // The trolley's centre, as (segment, arc length), for placing its entity.
  std::pair<int, double> centre(const Trolley& t) const;

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  int route_of(int seg) const;  // the successor a trolley leaving `seg` takes now
  // How far along `t.seg` its front may go, and what stops it there.
  // `k` is the trolley's place in its segment's list.
  struct Blocker {
    enum Kind { None, ByStop, ByTrolley } kind = None;
    int index = -1;
  };
  double limit_ahead(int ti, int k, bool predict, Blocker& by) const;
  std::string describe(const Blocker& b) const;
  bool straddles(const Stop& st) const;
  void unsubscribe(Trolley& t, int ti, const Blocker& by);
  void update_zones();
  void update_stops();
  bool in_zone(const Zone& z, int ti) const;
  bool rear_past(const Trolley& t, int seg, double at) const;  // its whole volume beyond `at` on `seg`
  bool zone_behind_beam(const Stop& st) const;                 // its sensor lies wholly before the beam

  Network net_;
  double length_, pitch_;
  double speed_ = 0;
  double chain_s_ = 0;
  double speed_step_ = 0;  // chain travel of the step under way
  std::vector<Trolley> trolleys_;
  std::vector<std::deque<int>> on_seg_;     // per segment, rear to front
  std::vector<std::vector<int>> stops_on_;  // per segment, its stops
  std::vector<int> diverter_of_;            // per segment, -1 or its diverter
  std::vector<Stop> stops_;
  std::vector<Zone> zones_;
  std::vector<Diverter> diverters_;
  std::vector<Trolley> initial_trolleys_;  // as added: what reset() goes back to
  std::vector<Stop> initial_stops_;
  std::vector<Zone> initial_zones_;
  std::vector<Diverter> initial_diverters_;
  void place_on_segment(int id);  // into its segment's list, by the front's position
  std::vector<char> done_;        // per trolley: processed in this step
  EventFn trolley_emit_;
};

}  // namespace pnf
