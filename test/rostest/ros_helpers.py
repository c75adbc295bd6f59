"""Small helpers for rostest nodes: wait on topics by wall time (the emulator owns sim time)."""
import threading
import time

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


def wait_service(name, srv_class, timeout=30.0):
    rospy.wait_for_service(name, timeout=timeout)
    return rospy.ServiceProxy(name, srv_class, persistent=False)
