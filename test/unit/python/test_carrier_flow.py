"""The PnF controller's decisions (production_control.carrier_flow), from stop states as the
stops report them: two stops in series, pnf_stop_2 upstream of pnf_stop_1, as in the
demonstrator."""
import os
import sys
from collections import namedtuple

from conftest import ROOT

sys.path.insert(0, os.path.join(ROOT, "catkin_ws", "src", "production_control", "src"))
from production_control.carrier_flow import CarrierFlow  # noqa: E402

Look = namedtuple("Look", "holding held_trolley releasing insert_pending")
FREE = Look(False, "", False, False)
UP, DOWN = "pnf_stop_2", "pnf_stop_1"


def holding(trolley):
    return Look(True, trolley, False, False)


def releasing(trolley):
    return Look(True, trolley, True, False)


def flow(**kw):
    return CarrierFlow([UP, DOWN], **kw)


def test_an_empty_carrier_goes_on_to_a_free_downstream_stop():
    f = flow()
    assert f.decide({UP: holding("t4"), DOWN: FREE}) == [(UP, "t4", "empty: on to pnf_stop_1, which has none")]
    # the last stop keeps its empty carrier for its robot
    assert f.decide({UP: FREE, DOWN: holding("t4")}) == []
    assert f.empty_carriers({UP: FREE, DOWN: holding("t4")}) == {UP: "", DOWN: "t4"}


def test_an_empty_carrier_waits_while_the_downstream_stop_is_busy():
    f = flow()
    for busy in (holding("t1"), releasing("t1"), Look(False, "", False, True), Look(False, "", True, False)):
        assert f.decide({UP: holding("t4"), DOWN: busy}) == [], busy
    f.leaving(UP, "t3")  # one on its way there
    assert f.decide({UP: holding("t4"), DOWN: FREE}) == []


def test_filled_carriers_go_on_wherever_they_are():
    f = flow()
    f.fill("t2")
    f.fill("t3")
    assert f.decide({UP: holding("t2"), DOWN: holding("t3")}) == [
        (UP, "t2", "filled: on to the painting line"), (DOWN, "t3", "filled: on to the painting line")]
    assert f.empty_carriers({UP: holding("t2"), DOWN: holding("t3")}) == {UP: "", DOWN: ""}


def test_a_trolley_held_and_let_go_between_two_looks_does_not_stay_on_its_way():
    # the demonstrator's stall at 4 of 6: t3 let go from upstream, held downstream and let go
    # again (filled) with no look in between that saw it held there
    f = flow()
    f.fill("t3")
    f.leaving(UP, "t3")
    assert f.others_on_the_way(DOWN) == ["t3"]
    f.leaving(DOWN, "t3")
    assert f.others_on_the_way(DOWN) == []
    assert f.decide({UP: holding("t4"), DOWN: FREE}) == [(UP, "t4", "empty: on to pnf_stop_1, which has none")]
    assert f.warnings == []


def test_a_trolley_seen_held_downstream_has_arrived():
    f = flow()
    f.leaving(UP, "t1")
    assert f.decide({UP: releasing("t1"), DOWN: FREE}) == []       # still leaving: on its way
    assert f.others_on_the_way(DOWN) == ["t1"]
    f.decide({UP: FREE, DOWN: holding("t1")})
    assert f.others_on_the_way(DOWN) == []


def test_a_trolley_that_passed_its_stop_unheld_is_dropped_and_said():
    f = flow()
    f.leaving(UP, "t1")
    f.decide({UP: holding("t1"), DOWN: holding("t0")})   # came round to the upstream stop again
    assert f.others_on_the_way(DOWN) == ["t1"]         # it is leaving towards DOWN again: kept
    f.leaving(DOWN, "t5")
    f2 = flow(on_the_way={DOWN: ["t1"]})
    f2.seen_at(DOWN, "t1")
    assert f2.others_on_the_way(DOWN) == [] and f2.warnings == []
    f3 = flow(on_the_way={UP: ["t7"]})                   # let go towards UP, turned up at DOWN
    f3.seen_at(DOWN, "t7")
    assert f3.others_on_the_way(UP) == [] and len(f3.warnings) == 1 and "t7" in f3.warnings[0]


def test_a_refused_release_leaves_the_trolley_where_it_is():
    f = flow()
    f.not_left(UP, "t4", f.leaving(UP, "t4"))
    assert f.others_on_the_way(DOWN) == []


def test_a_release_refused_because_it_was_already_made_keeps_the_trolley_on_its_way():
    # the robot's send_on let t2 go; the controller's own release of t2, decided from a look
    # before that, is refused (beam out): t2 is on its way all the same
    f = flow()
    assert f.leaving(UP, "t2")
    f.not_left(UP, "t2", f.leaving(UP, "t2"))
    assert f.others_on_the_way(DOWN) == ["t2"]
    assert f.decide({UP: holding("t3"), DOWN: FREE}) == []


def test_a_restarted_controller_carries_on_from_its_snapshot():
    f = flow()
    f.fill("t0")
    f.leaving(UP, "t4")              # killed here, before the release was made
    filled, way = f.snapshot()
    g = flow(filled=filled, on_the_way=way)
    assert g.is_filled("t0") and not g.is_filled("t4")
    # t4 is still held upstream, counted towards DOWN by itself only: it is let go again
    assert g.decide({UP: holding("t4"), DOWN: FREE}) == [(UP, "t4", "empty: on to pnf_stop_1, which has none")]
