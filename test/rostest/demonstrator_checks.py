"""What a demonstrator run must have done, read from the core's event log (events.jsonl in the
run's output folder: complete from the first frame, which a topic subscriber that joins after
the first workpieces were machined is not). Shared by the rostest and the two-host test."""
from emulator.event_log import read_events, where_workpieces_ended

__all__ = ["CONTROLLERS", "breakdown_problems", "finished_by", "problems", "read_events", "silent_nodes",
           "where_it_stands"]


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


def where_it_stands(out, last=3):
    """Where a run that did not finish stood, as text for a failure message: the sim time of its
    last event, and the last `last` events of each device, the quietest first (the device that
    stopped doing anything early is the likely culprit). A CI log keeps this; the run's folder
    it came from is gone with the machine."""
    import os
    try:
        events = read_events(os.path.join(out, "events.jsonl"))
    except OSError as e:
        return "no event log: %s" % e
    if not events:
        return "the event log is empty"
    by_device = {}
    for e in events:
        by_device.setdefault(e["device"], []).append(e)
    lines = ["%d events, the last at %.2f s of sim time; each device's last %d, the quietest first:"
             % (len(events), events[-1]["t"], last)]
    for device, es in sorted(by_device.items(), key=lambda kv: kv[1][-1]["t"]):
        shown = ["%.2f %s" % (e["t"], _fields(e)) for e in es[-last:]]
        lines.append("  %s: %s" % (device, "; ".join(shown)))
    return "\n".join(lines)


def _fields(event):
    return " ".join("%s=%s" % (k, "%.3g" % v if isinstance(v, float) else v)
                    for k, v in event.items() if k not in ("t", "frame", "device"))


def breakdown_problems(cnc):
    """What went wrong with one CNC machine's breakdown, from its events (empty: nothing). The
    demonstrator's fault plan breaks cnc_1 down at 7 s, while it machines its second workpiece
    when its cell's controller started with the world. In free mode the world runs on while a
    node starts, so a controller that was late gives its orders later, and the breakdown finds
    the machine idle (between two jobs, or before its first, the other cell taking the jobs
    meanwhile). Either way the broken machine takes no order, and a job it paused is finished
    after the repair. The step-mode scenario (reset_cnc) checks the pause frame for frame."""
    down = [e for e in cnc if e["event"] in ("breakdown", "repaired")]
    if [e["event"] for e in down] != ["breakdown", "repaired"]:
        return ["not one breakdown and its repair: %s" % down]
    broke, repaired = down
    out = ["the broken machine took %s at %.2f s" % (e["order"], e["t"]) for e in cnc
           if e["event"] == "order_accepted" and broke["t"] < e["t"] < repaired["t"]]
    if broke["order"]:
        if repaired["order"] != broke["order"] or repaired["remaining"] <= 0:
            out.append("the repair did not take up the paused job: %s, then %s" % (broke, repaired))
        finished = [e["t"] for e in cnc if e["event"] == "machined" and e["order"] == broke["order"]]
        if len(finished) != 1 or finished[0] <= repaired["t"]:
            out.append("the paused %s was machined at %s, not once after the repair at %.2f s"
                       % (broke["order"], finished, repaired["t"]))
    return out


CONTROLLERS = ["order_manager", "cell_1_controller", "cell_2_controller", "loader_1_controller", "loader_2_controller",
               "dispatcher", "unload_1_controller", "unload_2_controller", "pnf_controller", "reservations",
               "motion_controller", "planner", "traffic_manager", "agv_1_follower", "agv_2_follower", "agv_3_follower"]


def silent_nodes(caller, names=CONTROLLERS):
    """The nodes of `names` that do not answer the master's lookup and a getPid: a controller
    that died and is not respawned stops the plant for good, as a real one would."""
    from ros_helpers import node_pid
    out = []
    for name in names:
        try:
            node_pid(caller, "/" + name, timeout=2.0)
        except Exception as e:  # not registered, or registered and gone
            out.append("%s (%s)" % (name, e))
    return out


def finished_by(test, status, sim_limit, out, wall_limit=300.0):
    """Waits until the order manager's status (a ros_helpers.Collector) says the order list is
    finished; fails `test`, saying where the run stood, once the sim time passes `sim_limit` (the
    list takes ~200-260 s of it: it is stuck) or `wall_limit` s of wall time pass (the world
    itself stalled). Waiting long past either only makes CI slower to say the same."""
    import rospy
    status.wait_for(lambda ms: (ms and ms[-1].finished) or rospy.get_time() > sim_limit, timeout=wall_limit)
    if not (status.msgs and status.msgs[-1].finished):
        test.fail("orders not finished by %.0f s of sim time or %.0f s of wall time (sim time now %.1f s); "
                  "the last status: %s\nnodes not answering: %s\n%s"
                  % (sim_limit, wall_limit, rospy.get_time(), status.msgs[-1] if status.msgs else "none",
                     silent_nodes(rospy.get_name()) or "none", where_it_stands(out)))
