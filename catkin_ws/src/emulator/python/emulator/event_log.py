"""Reading the core's event log (events.jsonl in a run's output folder): one JSON object a
line, each with `t`, `frame`, `device`, `event` and the event's own fields. For tools that look
at a run afterwards (summaries, end-to-end checks); not part of the device API."""
import json


def read_events(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def where_workpieces_ended(events):
    """workpiece id -> what it is frozen onto at the end of the log (an entity name such as
    pnf/trolley_0/carrier/hook_1); workpieces free (moving, unfrozen) at the end are left out."""
    on = {}
    for e in events:
        if e["device"] == "workpieces" and e["event"] == "frozen":
            on[e["workpiece"]] = e["onto"]
        elif e["device"] == "workpieces" and e["event"] == "unfrozen":
            on.pop(e["workpiece"], None)
    return on
