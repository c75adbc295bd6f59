#!/usr/bin/python3
"""rostest: the emulator on the example scene, seen only through ROS (as a controller would)."""
import math

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from emulator_msgs.srv import Remove, Spawn, SpawnRequest, Step
from geometry_msgs.msg import Pose
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, Int32
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from ros_helpers import Collector, Scenario, wait_service


def spawn_request(**kw):
    req = SpawnRequest(shape="box", size=[0.2, 0.2, 0.2], body="dynamic", frame="world")
    req.pose = Pose()
    req.pose.orientation.w = 1.0
    for k, v in kw.items():
        setattr(req, k, v)
    return req


class CoreScenario(Scenario):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("core_scenario_test")
        cls.clock = Collector("/clock", Clock)
        cls.tf = Collector("/tf", TFMessage)
        cls.tf_static = Collector("/tf_static", TFMessage)
        cls.presence = Collector("/bin_sensor/presence", Bool)
        cls.diag = Collector("/diagnostics", DiagnosticArray)
        cls.markers = Collector("/emulator/scene_markers", MarkerArray)
        cls.spawn = wait_service("/spawner/spawn", Spawn)
        cls.remove = wait_service("/spawner/remove", Remove)

    def clock_now(self):
        self.assertTrue(self.clock.wait_for(lambda m: len(m) > 0))
        return self.clock.msgs[-1].clock.to_sec()

    def assert_clock_advances(self):
        t0 = self.clock_now()
        self.assertTrue(self.clock.wait_for(lambda m: m[-1].clock.to_sec() > t0 + 0.1),
                        "/clock did not advance past %.2f" % t0)

    def step_1_clock_advances(self):
        self.assert_clock_advances()

    def step_2_tf_carries_moving_entities(self):
        def frames(msgs):
            return {(t.header.frame_id, t.child_frame_id) for m in msgs for t in m.transforms}
        # the ball rolls, the dropper's boxes fall
        self.assertTrue(self.tf.wait_for(lambda m: ("world", "ball") in frames(m)), frames(self.tf.msgs))
        self.assertTrue(self.tf.wait_for(lambda m: any(c.startswith("dropper_") for _, c in frames(m))))
        static = self.tf_static.wait_for(
            lambda m: m and {t.child_frame_id for t in m[-1].transforms} >= {"floor", "bin", "ramp"})
        self.assertTrue(static)
        self.assertNotIn("ball", {t.child_frame_id for t in self.tf_static.msgs[-1].transforms})

    def step_3_presence_toggles_when_a_box_falls_in(self):
        # latched: the state now on connecting; then True when a dropped box lands in the bin and
        # False when it is removed again
        def toggled(msgs):
            values = [x.data for x in msgs][1:]  # after the latched one
            return True in values and False in values[values.index(True):]
        self.assertTrue(self.presence.wait_for(lambda m: len(m) > 0), "nothing latched on /bin_sensor/presence")
        self.assertTrue(self.presence.wait_for(toggled, timeout=60), [x.data for x in self.presence.msgs])

    def step_4_spawn_service_makes_a_falling_body(self):
        r = self.spawn(spawn_request(name="crate", pose=Pose(position=self._point(2, 2, 1.0))))
        self.assertTrue(r.success)
        self.assertEqual(r.name, "crate")

        def crate_heights(msgs):
            return [t.transform.translation.z for m in msgs for t in m.transforms if t.child_frame_id == "crate"]
        self.assertTrue(self.tf.wait_for(lambda m: len(crate_heights(m)) >= 3))
        self.assertTrue(self.tf.wait_for(lambda m: crate_heights(m) and abs(crate_heights(m)[-1] - 0.1) < 0.01))
        zs = crate_heights(self.tf.msgs)
        self.assertLess(zs[-1], zs[0])
        count = Collector("/spawner/count", Int32)
        self.assertTrue(count.wait_for(lambda m: m and m[-1].data == 1))
        self.assertTrue(self.remove(name="crate").success)
        self.assertTrue(count.wait_for(lambda m: m[-1].data == 0))

    def step_5_bad_calls_get_errors_and_the_emulator_runs_on(self):
        bad = [
            (spawn_request(pose=Pose(position=self._point(math.nan, 0, 1))), "NaN"),
            (spawn_request(shape="cone"), "shape: must be one of box, capsule, cylinder, sphere, not 'cone'"),
            (spawn_request(size=[0.1]), "a box needs 3 size values"),
            (spawn_request(frame="nowhere"), "frame 'nowhere' is not an entity"),
            (spawn_request(name="floor"), "exists already"),
            # issue 14: these aborted the process inside ODE, or were taken without a word
            (spawn_request(pose=Pose(position=self._point(0, 0, 1), orientation=self._quat(1e308, 0, 0, 1))),
             "pose.quat (x, y, z, w): must be in"),
            (spawn_request(size=[1e308, 0.1, 0.1]), "size values: must be in [1e-05, 10000], not 1e+308"),
            (spawn_request(mass=1e308), "mass: must be in [1e-06, 1e+06], not 1e+308"),
            (spawn_request(mass=1e-300), "mass: must be in [1e-06, 1e+06]"),
            (spawn_request(pose=Pose(position=self._point(1e308, 0, 1))), "pose.xyz (m): must be in [-10000, 10000]"),
            (spawn_request(name="x" * 10000), "10000 characters: at most 128"),
            (spawn_request(name="a//b"), "is not a valid ROS name"),
            (spawn_request(name="sunk", pose=Pose(position=self._point(2, 2, 0.0))),
             "would be made 0.100 m inside 'floor'"),
        ]
        for req, message in bad:
            with self.assertRaises(rospy.ServiceException) as cm:
                self.spawn(req)
            self.assertIn(message, str(cm.exception))
        with self.assertRaises(rospy.ServiceException) as cm:
            self.remove(name="floor")
        self.assertIn("was not spawned by spawner", str(cm.exception))
        step = wait_service("/emulator/step", Step)
        self.assertFalse(step(frames=0).success)
        r = step(frames=10)  # realtime and running: the loop runs its frames itself
        self.assertFalse(r.success)
        self.assertIn("only in step mode or while paused", r.message)
        self.assert_clock_advances()
        # the spawner is not faulted by bad requests, and still serves good ones
        r = self.spawn(spawn_request(name="after_errors", pose=Pose(position=self._point(-2, -2, 0.5))))
        self.assertTrue(r.success)
        self.remove(name="after_errors")

    def step_6_diagnostics_and_markers(self):
        def names(msgs):
            return {s.name for m in msgs for s in m.status}
        self.assertTrue(self.diag.wait_for(
            lambda m: {"emulator: core", "emulator: bin_sensor", "emulator: dropper"} <= names(m)))
        core = [s for m in self.diag.msgs for s in m.status if s.name == "emulator: core"][-1]
        keys = {kv.key for kv in core.values}
        reported = {"frame_ms_mean", "overruns", "entities", "devices"}  # names of values, not a timing check
        self.assertTrue(reported.issubset(keys), keys)
        self.assertTrue(self.markers.wait_for(lambda m: m and any(x.ns == "floor" for x in m[-1].markers)))

    @staticmethod
    def _quat(x, y, z, w):
        from geometry_msgs.msg import Quaternion
        return Quaternion(x=x, y=y, z=z, w=w)

    @staticmethod
    def _point(x, y, z):
        from geometry_msgs.msg import Point
        return Point(x=x, y=y, z=z)


if __name__ == "__main__":
    rostest.rosrun("emulator", "core_scenario", CoreScenario)
