"""What the PnF controller knows that the stops do not tell it, and what it decides from that:
which carriers are filled, and which trolleys it let go towards which stop. No ROS here, so the
decisions are tested without a master (test/unit/python/test_carrier_flow.py).

The stops are in series on the track, in flow order. A stop's look (its PnfStopState, or
anything with `holding`, `held_trolley`, `releasing`, `insert_pending`) comes from the device.
The trolleys on their way are kept by name, not counted: a trolley seen at a stop (held there,
or let go from there) is on its way to nowhere but the stop after it. Arrivals cannot be counted
from looks, since a trolley may be held and let go between two of them.
"""
import threading


def held(look):
    """The trolley a stop holds and is not letting go, or ""."""
    return look.held_trolley if look is not None and look.holding and not look.releasing else ""


class CarrierFlow:
    def __init__(self, stops, filled=(), on_the_way=None):
        self.stops = list(stops)
        self.downstream = {s: (self.stops[i + 1] if i + 1 < len(self.stops) else None)
                           for i, s in enumerate(self.stops)}
        self.filled = set(filled)
        self.on_the_way = {s: list((on_the_way or {}).get(s, [])) for s in self.stops}
        self.lock = threading.Lock()
        self.warnings = []           # trolleys found at a stop other than the one they were let go to

    def snapshot(self):
        """(filled, on_the_way) as plain lists and dicts: what a restarted controller needs."""
        with self.lock:
            return sorted(self.filled), {s: list(t) for s, t in self.on_the_way.items()}

    def take_warnings(self):
        """The warnings since the last call (and forgets them)."""
        with self.lock:
            out, self.warnings = self.warnings, []
            return out

    def fill(self, trolley):
        with self.lock:
            self.filled.add(trolley)

    def is_filled(self, trolley):
        with self.lock:
            return trolley in self.filled

    def others_on_the_way(self, stop, trolley=None):
        with self.lock:
            return [t for t in self.on_the_way[stop] if t != trolley]

    def seen_at(self, stop, trolley):
        with self.lock:
            for to, way in self.on_the_way.items():
                if trolley in way and to != self.downstream[stop]:
                    way.remove(trolley)
                    if to != stop:  # it passed the stop it was let go to unheld
                        self.warnings.append("%s, let go towards %s, is at %s" % (trolley, to, stop))

    def leaving(self, stop, trolley):
        """Before the release of `trolley` at `stop`: counted on its way to the next stop before
        the release, so a controller killed in between leaves it counted while still held
        (which only holds other trolleys back a while) rather than on its way uncounted.
        Returns whether this added it (pass that to not_left)."""
        self.seen_at(stop, trolley)
        nxt = self.downstream[stop]
        with self.lock:
            if not nxt or trolley in self.on_the_way[nxt]:
                return False
            self.on_the_way[nxt].append(trolley)
            return True

    def not_left(self, stop, trolley, added):
        """The release was refused. Only what leaving() added is taken back: refused because
        the trolley was already let go (by the other caller), it is on its way all the same."""
        nxt = self.downstream[stop]
        with self.lock:
            if added and trolley in self.on_the_way[nxt]:
                self.on_the_way[nxt].remove(trolley)

    def empty_carriers(self, looks):
        """stop -> the empty carrier's trolley held there, or ""."""
        out = {}
        for s in self.stops:
            t = held(looks.get(s))
            out[s] = t if t and not self.is_filled(t) else ""
        return out

    def decide(self, looks):
        """From one look at every stop (arrivals and decisions from the same states): the
        releases to make, [(stop, trolley, why)]. A filled carrier goes on to the painting line;
        an empty one to the next stop downstream when that one has none held, none on its way
        and is not letting one go or waiting to drop its beam (two in a row would reach its beam
        together)."""
        for s in self.stops:
            m = looks.get(s)
            if m is not None and m.holding and m.held_trolley:
                self.seen_at(s, m.held_trolley)
        releases = []
        for s in self.stops:
            trolley = held(looks.get(s))
            if not trolley:
                continue
            nxt = self.downstream[s]
            if self.is_filled(trolley):
                releases.append((s, trolley, "filled: on to the painting line"))
            elif nxt:
                n = looks.get(nxt)
                if n is not None and not n.holding and not n.releasing and not n.insert_pending \
                        and not self.others_on_the_way(nxt, trolley):
                    releases.append((s, trolley, "empty: on to %s, which has none" % nxt))
        return releases
