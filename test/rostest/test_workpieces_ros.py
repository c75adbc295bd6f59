#!/usr/bin/python3
"""rostest: a workpiece enters the plant at a CNC machine (the paper's section 5.1.2, steps 1 to
11, then settling and freezing), turns with the turntable, and the camera localizes it; bad
requests get clear answers."""
import math
import time

import rospy
import rostest
import tf2_ros
from emulator_msgs.msg import Event, MachineState, TurntableState
from emulator_msgs.srv import Locate, Produce
from std_srvs.srv import Trigger

from ros_helpers import Collector, Scenario, angle_between, wait_events, wait_service, world_pose


class WorkpiecesScenario(Scenario):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("workpieces_test")
        cls.events = Collector("/emulator/events", Event)
        cls.cnc = Collector("/cnc_1/state", MachineState)
        cls.tt = Collector("/tt_1/state", TurntableState)
        cls.produce = wait_service("/cnc_1/produce", Produce)
        cls.rotate = wait_service("/tt_1/rotate", Trigger)
        cls.locate = wait_service("/cam_1/locate", Locate)
        cls.tf = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.tf)

    def step_1_order_machining_drop_settle_freeze(self):
        self.assertTrue(self.cnc.wait_for(lambda m: m and m[-1].state == "idle"))
        # (1) an order reaches the producer (the CNC machine)
        r = self.produce(workpiece_type="bracket", order_id="order-1")
        self.assertTrue(r.accepted, r.message)
        self.assertTrue(self.cnc.wait_for(lambda m: m[-1].state == "machining" and m[-1].order_id == "order-1"))
        # bad requests while it machines: one order at a time; unknown types
        busy = self.produce(workpiece_type="plate", order_id="order-2")
        self.assertFalse(busy.accepted)
        self.assertIn("machining", busy.message)
        unknown = self.produce(workpiece_type="gear", order_id="order-3")
        self.assertFalse(unknown.accepted)
        self.assertIn("unknown workpiece type 'gear'", unknown.message)
        # (2)-(11) machined, the skin created, a body attached and posed, dynamics resumed; it
        # falls into the box, settles and freezes onto it
        ok = wait_events(self.events, lambda ev: any(e == "frozen" for _, e, _ in ev), timeout=60)
        self.assertTrue(ok, [(m.device, m.event) for m in self.events.msgs])
        seq = [(m.device, m.event) for m in self.events.msgs
               if m.device in ("cnc_1", "workpieces") and m.event != "configured"]
        self.assertEqual(seq, [("cnc_1", "order_accepted"), ("cnc_1", "order_refused"), ("cnc_1", "order_refused"),
                               ("cnc_1", "machined"), ("workpieces", "created"), ("workpieces", "dynamic"),
                               ("cnc_1", "produced"), ("cnc_1", "dropped"), ("workpieces", "frozen")])
        frozen = [f for d, e, f in ((m.device, m.event, __import__("json").loads(m.fields_json))
                                    for m in self.events.msgs)
                  if e == "frozen"][0]
        self.assertEqual(frozen["onto"], "tt_1/box_a")
        self.assertEqual(frozen["why"], "settled")
        self.assertTrue(self.cnc.wait_for(lambda m: m[-1].state == "idle" and m[-1].produced == 1))
        xyz, _ = world_pose(self.tf, "workpiece_1", timeout=5.0, until=lambda p: p[0] > 0.2)
        self.assertGreater(xyz[0], 0.2)  # in box_a, at the machine
        self.assertLess(xyz[2], 0.6)

    def step_2_turntable_brings_it_to_the_robot_and_the_camera_sees_it(self):
        r = self.rotate()
        self.assertTrue(r.success, r.message)
        again = self.rotate()
        self.assertFalse(again.success)
        self.assertIn("already turning", again.message)
        self.assertTrue(self.tt.wait_for(lambda m: m and not m[-1].turning and m[-1].turns == 1, timeout=30))
        self.assertEqual(self.tt.msgs[-1].box_at_robot, "tt_1/box_a")
        time.sleep(0.5)
        xyz, q = world_pose(self.tf, "workpiece_1")
        self.assertLess(xyz[0], -0.2)  # now on the robot side
        res = self.locate(workpiece_type="", frame="")
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.header.frame_id, "world")
        self.assertEqual([w.id for w in res.workpieces], [1])
        seen = res.workpieces[0]
        self.assertEqual(seen.type, "bracket")
        self.assertEqual(seen.entity, "workpiece_1")
        p = seen.pose.position
        self.assertLess(math.dist((p.x, p.y, p.z), xyz), 0.001)
        o = seen.pose.orientation
        self.assertLess(angle_between((o.x, o.y, o.z, o.w), q), math.radians(0.1))
        # in another frame
        rel = self.locate(workpiece_type="bracket", frame="tt_1/box_a")
        self.assertTrue(rel.success)
        self.assertEqual(rel.header.frame_id, "tt_1/box_a")
        self.assertLess(abs(rel.workpieces[0].pose.position.z), 0.1)
        self.assertEqual(len(self.locate(workpiece_type="plate", frame="world").workpieces), 0)

    def step_3_bad_locate_requests(self):
        r = self.locate(workpiece_type="", frame="nowhere")
        self.assertFalse(r.success)
        self.assertIn("unknown frame 'nowhere'", r.message)
        r = self.locate(workpiece_type="gear", frame="")
        self.assertFalse(r.success)
        self.assertIn("unknown workpiece type 'gear'", r.message)
        # the plant runs on
        self.assertTrue(self.produce(workpiece_type="plate", order_id="after").accepted)


if __name__ == "__main__":
    rostest.rosrun("emulator", "workpieces_scenario", WorkpiecesScenario)
