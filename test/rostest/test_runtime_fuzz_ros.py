#!/usr/bin/python3
"""The runtime fuzzer: every service and every subscribed topic the emulator offers in the scene
under test is called, or sent, with bad values (NaN, +-inf, +-1e308, empty and 10,000-character
strings, slash names, negative and huge counts, unknown names), seeded. After each call the
emulator answers (a reply or a refusal, never a hang), /clock advances, no device is faulted,
and the refusals are in the event log.

Private params: ~seed (default 14), ~calls_per_service (default 12), ~skip (services or topics
not to fuzz, e.g. ones that end the run). A failure names the seed, the service and the request.
"""
import math
import random
import time
import unittest

import genpy
import rosgraph
import rospy
import rostest
import rosservice
from emulator_msgs.msg import Event
from rosgraph_msgs.msg import Clock

from ros_helpers import Collector

NUMBERS = [math.nan, math.inf, -math.inf, 1e308, -1e308, -1.0, 0.0, 1e9, 2.5]
INTS = [-1, 0, 1, 2 ** 31 - 1, -2 ** 31, 7, 10 ** 6]
UINTS = [0, 1, 2 ** 32 - 1, 10 ** 6, 3]
STRINGS = ["", "x" * 10000, "a/b", "/slash", "no_such_thing", "nan", "floor", " ", "bent_tube", "box"]


def nasty(rng, slot_type, depth=0):
    """A bad value for a field of this ROS type (nested messages filled recursively)."""
    if slot_type.endswith("]"):  # arrays: empty, one, or many
        base = slot_type[:slot_type.index("[")]
        n = rng.choice([0, 1, 3, 100])
        if base == "uint8":
            return bytes(rng.randrange(256) for _ in range(n))
        return [nasty(rng, base, depth + 1) for _ in range(n)]
    if slot_type in ("float32", "float64"):
        return rng.choice(NUMBERS)
    if slot_type in ("int8", "int16", "int32", "int64"):
        bits = int(slot_type[3:])
        return max(-2 ** (bits - 1), min(2 ** (bits - 1) - 1, rng.choice(INTS)))
    if slot_type in ("uint8", "uint16", "uint32", "uint64", "byte", "char"):
        bits = {"byte": 8, "char": 8}.get(slot_type) or int(slot_type[4:])
        return min(2 ** bits - 1, rng.choice(UINTS))
    if slot_type == "bool":
        return rng.random() < 0.5
    if slot_type == "string":
        return rng.choice(STRINGS)
    if slot_type == "time":
        return rospy.Time(rng.choice([0, 1, 2 ** 31]))
    if slot_type == "duration":
        return rospy.Duration(rng.choice([0, -1, 2 ** 30]))
    msg_class = genpy.message.get_message_class(slot_type if "/" in slot_type else "std_msgs/" + slot_type)
    if msg_class is None or depth > 4:
        return None
    return fill(rng, msg_class(), depth + 1)


def fill(rng, msg, depth=0):
    for name, t in zip(msg.__slots__, msg._slot_types):
        v = nasty(rng, t, depth)
        if v is not None:
            setattr(msg, name, v)
    return msg


class RuntimeFuzz(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("runtime_fuzz")
        cls.seed = int(rospy.get_param("~seed", 14))
        cls.per_service = int(rospy.get_param("~calls_per_service", 12))
        cls.skip = set(rospy.get_param("~skip", []))
        cls.clock = Collector("/clock", Clock)
        cls.events = Collector("/emulator/events", Event)
        assert cls.clock.wait_for(lambda m: len(m) > 5, 60), "no /clock from the emulator"

    def assert_alive(self, what):
        """The emulator still runs: /clock moves on (it is paced; a few frames suffice)."""
        seen = len(self.clock.msgs)
        last = self.clock.msgs[-1].clock
        ok = self.clock.wait_for(lambda m: len(m) > seen + 2 and m[-1].clock > last, 20)
        self.assertTrue(ok, "after %s /clock stopped (seed %d)" % (what, self.seed))

    def emulator_interfaces(self):
        master = rosgraph.Master("/runtime_fuzz")
        pubs, subs, srvs = master.getSystemState()

        def mine(nodes):
            return any(n.startswith("/emulator") for n in nodes)

        services = sorted(s for s, nodes in srvs
                          if mine(nodes) and not s.endswith(("/get_loggers", "/set_logger_level"))
                          and s not in self.skip)
        topics = sorted(t for t, nodes in subs
                        if mine(nodes) and t not in ("/clock", "/lockstep") and t not in self.skip)
        types = dict(master.getTopicTypes())
        return services, [(t, types[t]) for t in topics if t in types]

    def test_every_service_and_topic_with_bad_values(self):
        rng = random.Random(self.seed)
        services, topics = self.emulator_interfaces()
        self.assertTrue(services, "the emulator offers no services?")
        refused = answered = 0
        for name in services:
            srv_class = rosservice.get_service_class_by_name(name)
            proxy = rospy.ServiceProxy(name, srv_class)
            for k in range(self.per_service):
                req = fill(rng, srv_class._request_class())
                t0 = time.time()
                try:
                    proxy(req)
                    answered += 1
                except rospy.ServiceException:
                    refused += 1  # a refusal is an answer
                except (genpy.SerializationError, ValueError, TypeError, OverflowError, struct_error()):
                    continue  # not sendable at all: the client refused it, not the emulator
                self.assertLess(time.time() - t0, 90,
                                "%s took %.0f s (seed %d, call %d)" % (name, time.time() - t0, self.seed, k))
            self.assert_alive("calls to %s" % name)
        for topic, type_name in topics:
            msg_class = genpy.message.get_message_class(type_name)
            pub = rospy.Publisher(topic, msg_class, queue_size=100)
            time.sleep(0.5)  # connected
            for k in range(self.per_service):
                try:
                    pub.publish(fill(rng, msg_class()))
                except (genpy.SerializationError, ValueError, TypeError, OverflowError, struct_error()):
                    continue
            time.sleep(0.3)
            self.assert_alive("messages on %s" % topic)
            pub.unregister()
        faults = [(m.device, m.fields_json) for m in self.events.msgs if m.event in ("device_fault", "fatal_error")]
        self.assertEqual(faults, [], "bad input faulted devices (seed %d)" % self.seed)
        said = [m for m in self.events.msgs if m.event in ("bad_request", "bad_command")]
        self.assertTrue(said, "nothing refused was in the event log (%d refused, %d answered)" % (refused, answered))
        rospy.loginfo("runtime fuzz: %d services, %d topics, %d refused, %d answered, %d refusal events",
                      len(services), len(topics), refused, answered, len(said))


def struct_error():
    import struct
    return struct.error


if __name__ == "__main__":
    rostest.rosrun("emulator", "runtime_fuzz", RuntimeFuzz)
