#include "line.hpp"

#include <algorithm>
#include <cmath>

namespace pnf {

namespace {
constexpr double kTouch = 1e-9;  // gap that still counts as touching (m)
constexpr double kClear = 1e-6;  // gap that counts as cleared (m)
double posmod(double a, double m) {
  double r = std::fmod(a, m);
  return r < 0 ? r + m : r;
}
}  // namespace

Line::Line(Network net, double trolley_length, double dog_pitch)
    : net_(std::move(net)), length_(trolley_length), pitch_(dog_pitch) {
  net_.validate();
  if (!(length_ > 0)) throw TrackError("trolley length must be positive");
  if (pitch_ < 0) throw TrackError("dog pitch must be >= 0");
  on_seg_.resize(net_.size());
  stops_on_.resize(net_.size());
  diverter_of_.assign(net_.size(), -1);
}

int Line::add_trolley(const std::string& name, int seg, double front) {
  const Segment& sg = net_.segment(seg);
  if (front < length_ - 1e-9 || front > sg.length() + 1e-9)
    throw TrackError("trolley '" + name + "': its front must lie between " + std::to_string(length_) +
                     " (one trolley length) and " + std::to_string(sg.length()) + " (the end) of segment '" +
                     sg.name() + "', not " + std::to_string(front));
  auto& dq = on_seg_[seg];
  for (int o : dq) {
    const Trolley& t = trolleys_[o];
    if (front > t.s - length_ + 1e-9 && front - length_ < t.s - 1e-9)
      throw TrackError("trolley '" + name + "' at " + std::to_string(front) + " overlaps trolley '" + t.name + "' at " +
                       std::to_string(t.s));
  }
  Trolley t;
  t.name = name;
  t.seg = seg;
  t.s = front;
  trolleys_.push_back(t);
  initial_trolleys_.push_back(t);
  const int id = int(trolleys_.size()) - 1;
  place_on_segment(id);
  return id;
}

void Line::place_on_segment(int id) {
  auto& dq = on_seg_[trolleys_[id].seg];
  auto pos =
      std::upper_bound(dq.begin(), dq.end(), trolleys_[id].s, [&](double s, int o) { return s < trolleys_[o].s; });
  dq.insert(pos, id);
}

void Line::reset() {
  trolleys_ = initial_trolleys_;
  for (auto& dq : on_seg_) dq.clear();
  for (int i = 0; i < int(trolleys_.size()); ++i) place_on_segment(i);
  stops_ = initial_stops_;
  zones_ = initial_zones_;
  diverters_ = initial_diverters_;
  chain_s_ = 0;
  speed_step_ = 0;
  done_.clear();
}

int Line::add_stop(const std::string& name, int seg, double at, EventFn emit) {
  if (at < 0 || at > net_.segment(seg).length())
    throw TrackError("stop '" + name + "': at " + std::to_string(at) + " is off segment '" + net_.segment(seg).name() +
                     "' (0 to " + std::to_string(net_.segment(seg).length()) + ")");
  Stop s;
  s.name = name;
  s.seg = seg;
  s.at = at;
  s.emit = std::move(emit);
  stops_.push_back(s);
  initial_stops_.push_back(s);
  stops_on_[seg].push_back(int(stops_.size()) - 1);
  return int(stops_.size()) - 1;
}

int Line::add_zone(const std::string& name, int seg, double from, double length, EventFn emit) {
  if (from < 0 || !(length > 0) || from + length > net_.segment(seg).length())
    throw TrackError("presence zone '" + name + "': [" + std::to_string(from) + ", " + std::to_string(from + length) +
                     "] must lie on segment '" + net_.segment(seg).name() + "' (0 to " +
                     std::to_string(net_.segment(seg).length()) + ")");
  Zone z;
  z.name = name;
  z.seg = seg;
  z.from = from;
  z.to = from + length;
  z.emit = std::move(emit);
  zones_.push_back(z);
  initial_zones_.push_back(z);
  return int(zones_.size()) - 1;
}

int Line::add_diverter(const std::string& name, int seg, EventFn emit) {
  if (net_.next(seg).size() != 2)
    throw TrackError("diverter '" + name + "': segment '" + net_.segment(seg).name() +
                     "' is not a switch (it needs two successors)");
  if (diverter_of_[seg] >= 0)
    throw TrackError("diverter '" + name + "': segment '" + net_.segment(seg).name() + "' has a diverter already");
  Diverter d;
  d.name = name;
  d.seg = seg;
  d.emit = std::move(emit);
  diverters_.push_back(d);
  initial_diverters_.push_back(d);
  diverter_of_[seg] = int(diverters_.size()) - 1;
  return diverter_of_[seg];
}

int Line::find_zone(const std::string& name) const {
  for (size_t i = 0; i < zones_.size(); ++i)
    if (zones_[i].name == name) return int(i);
  return -1;
}

Result Line::set_speed(double v) {
  if (!std::isfinite(v) || v < 0) return {false, "chain speed must be finite and >= 0 m/s, not " + std::to_string(v)};
  speed_ = v;
  return {true, "speed " + std::to_string(v) + " m/s"};
}

Result Line::set_route(int di, const std::string& next_segment) {
  Diverter& d = diverters_.at(di);
  const auto& nx = net_.next(d.seg);
  for (size_t k = 0; k < nx.size(); ++k)
    if (net_.segment(nx[k]).name() == next_segment) {
      d.route = int(k);
      if (d.emit) d.emit("route", emu::JsonFields().add("to", next_segment));
      return {true, "trolleys leaving '" + net_.segment(d.seg).name() + "' go to '" + next_segment + "'"};
    }
  return {false, "'" + next_segment + "' does not follow segment '" + net_.segment(d.seg).name() + "' (it leads to '" +
                     net_.segment(nx[0]).name() + "' or '" + net_.segment(nx[1]).name() + "')"};
}

int Line::route_of(int seg) const {
  const auto& nx = net_.next(seg);
  const int d = diverter_of_[seg];
  return nx[d >= 0 ? diverters_[d].route : 0];
}

bool Line::straddles(const Stop& st) const {
  for (int ti : on_seg_[st.seg]) {
    const Trolley& t = trolleys_[ti];
    if (t.s - length_ < st.at - kClear && t.s > st.at + kClear) return true;
  }
  for (int nx : net_.next(st.seg))
    for (int ti : on_seg_[nx]) {
      const Trolley& t = trolleys_[ti];
      if (t.s >= length_) break;  // sorted: the rest have their rear on nx
      if (t.prev_seg == st.seg && net_.segment(st.seg).length() + t.s - length_ < st.at - kClear) return true;
    }
  return false;
}

Result Line::block(int si, bool insert) {
  Stop& st = stops_.at(si);
  if (st.jammed) {
    if (st.emit) st.emit("block", emu::JsonFields().add("beam", insert ? "in" : "out").add("jammed", true));
    return {true, insert ? "beam in" : "beam out"};  // as the actuator was told; it does not move
  }
  st.changed = true;
  st.releasing = -1;  // an explicit command ends a release in progress
  if (!insert) {
    st.inserted = false;
    st.pending_insert = false;
    if (st.emit) st.emit("block", emu::JsonFields().add("beam", "out"));
    return {true, "beam out"};
  }
  if (st.inserted) return {true, "beam already in"};
  if (straddles(st)) {
    // The blade cannot cut a trolley: it rests on it and drops in behind it.
    st.pending_insert = true;
    if (st.emit) st.emit("block", emu::JsonFields().add("beam", "pending"));
    return {true, "a trolley straddles the beam position: the beam drops in as soon as it is past"};
  }
  st.inserted = true;
  st.pending_insert = false;
  if (st.emit) st.emit("block", emu::JsonFields().add("beam", "in"));
  return {true, "beam in"};
}

Result Line::release_one(int si) {
  Stop& st = stops_.at(si);
  if (!st.inserted)
    return {false, "stop '" + st.name + "': the beam is out, so nothing is held to release (block first)"};
  if (st.held < 0) return {false, "stop '" + st.name + "': no trolley is held at the beam"};
  if (st.jammed) {
    if (st.emit) st.emit("release_one", emu::JsonFields().add("trolley", trolleys_[st.held].name).add("jammed", true));
    return {true, "releasing trolley '" + trolleys_[st.held].name + "'"};
  }
  st.inserted = false;
  st.releasing = st.held;
  st.released_seen = false;
  st.beam_returning = false;
  ++st.releases;
  st.changed = true;
  if (st.emit) st.emit("release_one", emu::JsonFields().add("trolley", trolleys_[st.held].name));
  return {true, "releasing trolley '" + trolleys_[st.held].name + "'"};
}

std::string Line::describe(const Blocker& b) const {
  switch (b.kind) {
    case Blocker::ByStop:
      return "stop " + stops_[b.index].name;
    case Blocker::ByTrolley:
      return "trolley " + trolleys_[b.index].name;
    default:
      return "";
  }
}

void Line::unsubscribe(Trolley& t, int ti, const Blocker& by) {
  t.subscribed = false;
  t.blocked_by = describe(by);
  if (by.kind == Blocker::ByStop) {
    stops_[by.index].held = ti;
    stops_[by.index].changed = true;
  }
  if (trolley_emit_)
    trolley_emit_("unsubscribed",
                  emu::JsonFields().add("trolley", t.name).add("blocked_by", t.blocked_by).add("at", t.s));
}

double Line::limit_ahead(int ti, int k, bool predict, Blocker& by) const {
  const Trolley& t = trolleys_[ti];
  const Segment& sg = net_.segment(t.seg);
  double lim = kInf;
  // the trolley ahead: next in this segment's list, or the rear-most on the route's next segment
  const auto& dq = on_seg_[t.seg];
  int leader = -1;
  double offset = 0;
  if (k + 1 < int(dq.size())) {
    leader = dq[k + 1];
  } else {
    const int nx = route_of(t.seg);
    const auto& nq = on_seg_[nx];
    if (!nq.empty() && nq.front() != ti) {
      leader = nq.front();
      offset = sg.length();
    }
  }
  if (leader >= 0) {
    const Trolley& l = trolleys_[leader];
    double ls = l.s;
    if (predict && !done_[leader] && l.subscribed) ls += std::max(0.0, speed_step_ - l.wait);
    const double rear = offset + ls - length_;
    if (rear < lim) {
      lim = rear;
      by = {Blocker::ByTrolley, leader};
    }
  }
  for (int si : stops_on_[t.seg]) {
    const Stop& st = stops_[si];
    if (st.inserted && st.at >= t.s - kTouch && st.at < lim) {
      lim = st.at;
      by = {Blocker::ByStop, si};
    }
  }
  const int nx = route_of(t.seg);
  for (int si : stops_on_[nx]) {
    const Stop& st = stops_[si];
    if (st.inserted && sg.length() + st.at < lim && (nx != t.seg || st.at < t.s - kTouch)) {
      lim = sg.length() + st.at;
      by = {Blocker::ByStop, si};
    }
  }
  return lim;
}

void Line::step(double dt) {
  const double d = speed_ * dt;
  speed_step_ = d;
  chain_s_ += d;
  done_.assign(trolleys_.size(), 0);
  for (size_t seg = 0; seg < on_seg_.size(); ++seg) {
    auto& dq = on_seg_[seg];
    for (int k = int(dq.size()) - 1; k >= 0; --k) {
      const int ti = dq[k];
      if (done_[ti]) continue;  // arrived from an earlier segment this step
      Trolley& t = trolleys_[ti];
      t.moved = false;
      Blocker by;
      const double lim = limit_ahead(ti, k, true, by);
      if (t.subscribed) {
        double adv = d;
        if (t.wait > 0) {
          if (t.wait >= d) {
            t.wait -= d;
            adv = 0;
          } else {
            adv = d - t.wait;
            t.wait = 0;
            if (trolley_emit_) trolley_emit_("engaged", emu::JsonFields().add("trolley", t.name));
          }
        }
        if (adv > 0) {
          double ns = t.s + adv;
          if (ns >= lim - kTouch) {
            ns = std::max(t.s, lim);
            t.moved = ns > t.s;
            t.s = ns;
            unsubscribe(t, ti, by);
          } else {
            t.s = ns;
            t.moved = true;
          }
        }
      } else if (lim - t.s > kClear) {
        // the interference has cleared: back on the chain, moving when the next dog comes
        t.subscribed = true;
        t.wait = pitch_ > 0 ? posmod(t.s - chain_s_, pitch_) : 0;
        for (int si : stops_on_[t.seg])
          if (stops_[si].held == ti) {
            stops_[si].held = -1;
            stops_[si].changed = true;
          }
        if (trolley_emit_)
          trolley_emit_("resubscribed", emu::JsonFields().add("trolley", t.name).add("was_blocked_by", t.blocked_by));
        t.blocked_by.clear();
      }
      done_[ti] = 1;
    }
    // past the end: on to the route's next segment
    const double len = net_.segment(int(seg)).length();
    while (!dq.empty() && trolleys_[dq.back()].s > len) {
      const int ti = dq.back();
      dq.pop_back();
      Trolley& t = trolleys_[ti];
      const int nx = route_of(int(seg));
      t.s -= len;
      t.prev_seg = int(seg);
      t.seg = nx;
      on_seg_[nx].push_front(ti);
      const int dv = diverter_of_[seg];
      if (dv >= 0 && diverters_[dv].emit)
        diverters_[dv].emit("diverted", emu::JsonFields().add("trolley", t.name).add("to", net_.segment(nx).name()));
    }
  }
  // Leaders ahead across a segment end were predicted; a leader that stopped short this step
  // may leave its follower a little into it: put the follower at its rear.
  for (size_t seg = 0; seg < on_seg_.size(); ++seg) {
    if (on_seg_[seg].empty()) continue;
    const int ti = on_seg_[seg].back();
    Trolley& t = trolleys_[ti];
    Blocker by;
    const double lim = limit_ahead(ti, int(on_seg_[seg].size()) - 1, false, by);
    if (t.s > lim + kTouch) {
      t.s = std::max(lim, 0.0);
      if (t.subscribed) unsubscribe(t, ti, by);
    }
  }
  update_zones();
  update_stops();
}

bool Line::in_zone(const Zone& z, int ti) const {
  const Trolley& t = trolleys_[ti];
  if (t.seg == z.seg) return t.s > z.from && t.s - length_ < z.to;
  if (t.prev_seg == z.seg && t.s < length_) return net_.segment(z.seg).length() + t.s - length_ < z.to;
  return false;
}

void Line::update_zones() {
  for (auto& z : zones_) {
    std::vector<int> inside;
    const auto& dq = on_seg_[z.seg];
    // sorted by front: the candidates have their front in (from, to + length]
    auto first = std::partition_point(dq.begin(), dq.end(), [&](int o) { return trolleys_[o].s <= z.from; });
    for (auto it = first; it != dq.end() && trolleys_[*it].s - length_ < z.to; ++it) inside.push_back(*it);
    for (int nx : net_.next(z.seg))
      for (int ti : on_seg_[nx]) {
        if (trolleys_[ti].s >= length_) break;
        if (in_zone(z, ti)) inside.push_back(ti);
      }
    const bool occ = !inside.empty();
    if (occ != z.occupied) {
      z.occupied = occ;
      z.changed = true;
      if (z.emit) {
        const int who = occ ? inside.front() : (z.inside.empty() ? -1 : z.inside.front());
        z.emit("presence", emu::JsonFields().add("value", occ).add("trolley", who >= 0 ? trolleys_[who].name : ""));
      }
    }
    z.inside = std::move(inside);
  }
}

bool Line::rear_past(const Trolley& t, int seg, double at) const {
  if (t.seg == seg) return t.s - length_ >= at - kTouch;
  if (t.prev_seg == seg && t.s < length_) return net_.segment(seg).length() + t.s - length_ >= at - kTouch;
  return true;  // on another segment altogether
}

bool Line::zone_behind_beam(const Stop& st) const {
  // a sensor that ends before the held trolley's rear never sees it leave: the beam is the proof
  const Zone& z = zones_[st.zone];
  return z.seg == st.seg && z.to <= st.at - length_;
}

void Line::update_stops() {
  for (auto& st : stops_) {
    if (st.releasing >= 0) {
      const Trolley& t = trolleys_[st.releasing];
      // As in the paper (steps 11 to 16): the beam drops into the first gap behind the released
      // trolley, as soon as its rear has passed, so the next is held there. The sensor only
      // confirms the passage: waiting for it let a trolley that followed at once slip through.
      if (!st.beam_returning && rear_past(t, st.seg, st.at)) {
        st.beam_returning = true;
        st.pending_insert = true;
        st.changed = true;
      }
      bool past = st.beam_returning;
      if (st.zone >= 0) {
        const bool in = in_zone(zones_[st.zone], st.releasing);
        if (in) st.released_seen = true;
        past = st.beam_returning && (st.released_seen || zone_behind_beam(st)) && !in;
      }
      if (past) {
        if (st.emit) st.emit("trolley_past", emu::JsonFields().add("trolley", t.name));
        st.releasing = -1;
        st.changed = true;
      }
    }
    if (st.pending_insert && !st.jammed && !straddles(st)) {
      st.pending_insert = false;
      st.inserted = true;
      st.changed = true;
      if (st.emit) st.emit("beam_in", emu::JsonFields());
    }
  }
}

std::pair<int, double> Line::centre(const Trolley& t) const {
  const double c = t.s - length_ / 2;
  if (c >= 0 || t.prev_seg < 0) return {t.seg, std::max(c, 0.0)};
  return {t.prev_seg, net_.segment(t.prev_seg).length() + c};
}

}  // namespace pnf
