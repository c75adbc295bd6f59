"""The demonstrator's breakdown check (test/rostest/demonstrator_checks.breakdown_problems) on
the three shapes free-mode runs have shown, taken from real event logs: the plan's breakdown at
7 s pausing the job in the machine; finding it idle between two jobs (the 4.5 s plan); and
before its first (its cell's controller started 6 s of wall time late, as on a loaded CI
machine: the old check failed that run with "the breakdown found the machine idle"). And what
it must catch."""
import os
import sys

from conftest import ROOT

sys.path.insert(0, os.path.join(ROOT, "test", "rostest"))
from demonstrator_checks import breakdown_problems  # noqa: E402


def ev(t, event, **fields):
    return dict(t=t, device="cnc_1", event=event, **fields)


PAUSED = [ev(0.0, "order_accepted", order="o1"), ev(4.01, "machined", order="o1"),
          ev(5.16, "order_accepted", order="o2"), ev(7.0, "breakdown", order="o2", remaining=2.16),
          ev(67.0, "repaired", order="o2", remaining=2.16), ev(69.09, "machined", order="o2")]
BETWEEN_JOBS = [ev(0.0, "order_accepted", order="o1"), ev(4.01, "machined", order="o1"),
                ev(4.5, "breakdown", order="", remaining=0.0), ev(64.5, "repaired", order="", remaining=0.0),
                ev(64.62, "order_accepted", order="o2"), ev(68.62, "machined", order="o2")]
BEFORE_ANY = [ev(7.0, "breakdown", order="", remaining=0.0), ev(67.0, "repaired", order="", remaining=0.0)]


def test_every_shape_a_free_mode_run_has_shown_passes():
    for events in (PAUSED, BETWEEN_JOBS, BEFORE_ANY):
        assert breakdown_problems(events) == [], events


def test_a_broken_machine_that_takes_an_order_is_caught():
    took = sorted(BETWEEN_JOBS + [ev(30.0, "order_accepted", order="o9")], key=lambda e: e["t"])
    assert breakdown_problems(took) == ["the broken machine took o9 at 30.00 s"]


def test_a_paused_job_lost_or_finished_while_broken_is_caught():
    lost = [e for e in PAUSED if not (e["event"] == "machined" and e["order"] == "o2")]
    assert "not once after the repair" in breakdown_problems(lost)[0]
    early = [dict(e, t=20.0) if e["event"] == "machined" and e["order"] == "o2" else e for e in PAUSED]
    assert "not once after the repair" in breakdown_problems(early)[0]
    forgot = [dict(e, order="", remaining=0.0) if e["event"] == "repaired" else e for e in PAUSED]
    assert "did not take up the paused job" in breakdown_problems(forgot)[0]


def test_no_breakdown_or_two_are_caught():
    assert "not one breakdown" in breakdown_problems(PAUSED[:3])[0]
    twice = PAUSED + [ev(80.0, "breakdown", order="", remaining=0.0), ev(90.0, "repaired", order="", remaining=0.0)]
    assert "not one breakdown" in breakdown_problems(twice)[0]
