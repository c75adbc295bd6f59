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


def fault_spans(events):
    """Every injected fault of the log, in the order they began: dicts of device, fault, source
    (request, schedule, random), begin and end (sim s; end None while it lasts at the log's
    end), lasted (s) and why it ended (over, cleared, reset)."""
    spans, open_ = [], {}
    for e in events:
        if e["event"] == "fault_begin":
            span = {"device": e["device"], "fault": e["fault"], "source": e.get("source", ""), "begin": e["t"],
                    "end": None, "lasted": None, "why": None}
            open_[(e["device"], e["fault"])] = span
            spans.append(span)
        elif e["event"] == "fault_end" and (e["device"], e["fault"]) in open_:
            span = open_.pop((e["device"], e["fault"]))
            span.update(end=e["t"], lasted=e.get("lasted"), why=e.get("why"))
    return spans
