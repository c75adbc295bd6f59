"""Small helpers for rostest nodes: wait on topics by wall time (the emulator owns sim time)."""
import re
import traceback
import threading
import time
import unittest

import rospy


class Collector:
    """Keeps every message of a topic, with a condition to wait on."""

    def __init__(self, topic, msg_class):
        self.msgs = []
        self._cv = threading.Condition()
        self.sub = rospy.Subscriber(topic, msg_class, self._on)

    def _on(self, msg):
        with self._cv:
            self.msgs.append(msg)
            self._cv.notify_all()

    def wait_for(self, predicate, timeout=30.0):
        """Waits until predicate(msgs) is true; returns it (false on timeout)."""
        deadline = time.time() + timeout
        with self._cv:
            while True:
                result = predicate(self.msgs)
                if result or time.time() > deadline:
                    return result
                self._cv.wait(0.05)


def node_pid(caller, name, timeout=None):
    """The pid of node `name` as it answers itself (the master's lookup, then the node's own
    getPid): raises if the master does not know it or it does not answer within `timeout` s."""
    import socket
    import xmlrpc.client
    import rosgraph
    api = rosgraph.Master(caller).lookupNode(name)
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        return xmlrpc.client.ServerProxy(api).getPid(caller)[2]
    finally:
        socket.setdefaulttimeout(old)


def wait_service(name, srv_class, timeout=30.0):
    rospy.wait_for_service(name, timeout=timeout)
    return rospy.ServiceProxy(name, srv_class, persistent=False)


def event_fields(e):
    import json
    return json.loads(e.fields_json)


def wait_events(collector, pred, timeout=30.0):
    """Waits until pred(list of (device, event, fields)) holds."""
    def view(msgs):
        return pred([(m.device, m.event, event_fields(m)) for m in msgs])
    return collector.wait_for(view, timeout)


def world_pose(buffer, frame, timeout=10.0, until=None):
    """(xyz, quat xyzw) of `frame` in world, from tf; with `until(xyz)`, the first that meets it
    within the timeout (else the last). A workpiece frozen onto a box is re-parented on
    /tf_static, which can arrive after the event that says so: until then tf still has it on its
    pool body, which has gone back to the pool."""
    import time
    import rospy
    end = time.time() + timeout
    while True:
        t = buffer.lookup_transform("world", frame, rospy.Time(0), rospy.Duration(max(0.1, end - time.time())))
        tr, q = t.transform.translation, t.transform.rotation
        xyz = (tr.x, tr.y, tr.z)
        if until is None or until(xyz) or time.time() > end:
            return xyz, (q.x, q.y, q.z, q.w)
        time.sleep(0.05)


def angle_between(q1, q2):
    import math
    d = abs(sum(a * b for a, b in zip(q1, q2)))
    return 2 * math.acos(min(1.0, d))


class Scenario(unittest.TestCase):
    """The steps of one emulator run, in order: the methods step_1_..., step_2_..., ... (ordered
    by their number, not as text) run by one test, each seeing what those before it left. A
    failing step is reported by its name and the next steps still run."""

    def test_scenario(self):
        steps = sorted((m for m in dir(self) if re.match(r"step_\d+_", m)), key=lambda m: int(m.split("_")[1]))
        self.assertTrue(steps, "a scenario without steps")
        for name in steps:
            with self.subTest(step=name):
                try:
                    getattr(self, name)()
                except Exception:
                    # rosunit's report names a failed subtest "runTest" and drops its message:
                    # the test's own log (ROS_HOME/log/<run>/<test>.log) keeps which step and why
                    rospy.logerr("%s failed:\n%s", name, traceback.format_exc())
                    raise
