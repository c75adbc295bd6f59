"""What a demonstrator run must have done, read from the core's event log (events.jsonl in the
run's output folder: complete from the first frame, which a topic subscriber that joins after
the first workpieces were machined is not). Shared by the rostest and the two-host test."""
from emulator.event_log import read_events, where_workpieces_ended

__all__ = ["problems", "read_events"]


def problems(events, workpieces):
    """What went wrong, as sentences (empty: nothing): `workpieces` machined, none twice, each
    ended on a carrier's hook pin (pnf/<trolley>/carrier/hook_N), one per carrier, none lost,
    no AGV bumper pressed."""
    out = []
    made = [e["workpiece"] for e in events if e["event"] == "dropped"]
    if len(made) != workpieces:
        out.append("%d workpieces machined, not %d: %s" % (len(made), workpieces, made))
    if len(set(made)) != len(made):
        out.append("a workpiece id twice: %s" % made)
    last_frozen = where_workpieces_ended(events)
    for w in made:
        if "/carrier/hook_" not in last_frozen.get(w, ""):
            out.append("workpiece %d ended on %s, not a carrier's hook" % (w, last_frozen.get(w)))
    carriers = [last_frozen[w].split("/")[1] for w in made if "/carrier" in last_frozen.get(w, "")]
    if len(set(carriers)) != len(carriers):
        out.append("two workpieces on one carrier: %s" % sorted(last_frozen.items()))
    lost = [e for e in events if e["event"] == "destroyed"]
    if lost:
        out.append("workpieces lost: %s" % lost)
    bumps = [e for e in events if e["event"] == "bumper" and e.get("value")]
    if bumps:
        out.append("AGVs collided: %s" % bumps)
    return out
