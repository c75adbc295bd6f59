#!/usr/bin/python3
"""The robot cell through ROS: a linear tool move (accuracy, straightness), RTDE (ur_rtde)
against joint_states and tf while the arm moves, joint_states and tf against
robot_state_publisher, pick and place of a workpiece, the watchdog when the motion controller
is killed mid-move, and bad commands."""
import math
import os
import signal
import sys
import time

import actionlib
import numpy as np
import rospy
import rostest
import tf2_ros
from emulator_msgs.msg import Event, RobotStatus
from emulator_msgs.srv import Produce
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Clock
from motion_control.msg import MoveAction, MoveGoal, PickPlaceAction, PickPlaceGoal
from std_srvs.srv import Trigger
from tf2_msgs.msg import TFMessage
from trajectory_msgs.msg import JointTrajectoryPoint

from actionlib import SimpleGoalState
from sensor_msgs.msg import JointState

from ros_helpers import Collector, Scenario, event_fields, node_pid, wait_service

sys.path.append(os.path.join(os.path.dirname(os.path.realpath(__file__)), ".."))  # test/, past the devel link
from ur_rtde_client import MISSING, rtde_receive  # noqa: E402 (the venv's ur_rtde)

BASE = "robot_1/base_link"
TCP = "robot_1/tcp"


def lookup(buffer, parent, child, timeout=5.0):
    t = buffer.lookup_transform(parent, child, rospy.Time(0), rospy.Duration(timeout))
    tr, q = t.transform.translation, t.transform.rotation
    return np.array([tr.x, tr.y, tr.z]), np.array([q.x, q.y, q.z, q.w])


def settled(buffer, parent, child, timeout=3.0):
    """Where `child` comes to rest: a motion's result may arrive while the arm makes its last
    servo cycle, and /tf (50 Hz) carries the pose of a frame up to 20 ms before the lookup."""
    deadline = time.time() + timeout
    last = lookup(buffer, parent, child)[0]
    while time.time() < deadline:
        time.sleep(0.1)
        now = lookup(buffer, parent, child)[0]
        if np.linalg.norm(now - last) < 1e-7:
            return now
        last = now
    return last


def angle(q1, q2):
    return 2 * math.acos(min(1.0, abs(float(np.dot(q1, q2)))))


class SimClock:
    """The latest /clock: the emulator's sim time, whatever this node's rospy time follows."""

    def __init__(self):
        self.now = 0.0
        rospy.Subscriber("/clock", Clock, self._on, queue_size=1)

    def _on(self, msg):
        self.now = msg.clock.to_sec()


class TcpPath:
    """Every pose of robot_1/tcp in its base frame that /tf carried (every frame it moved), as
    points and by stamp (sim time, rounded to the microsecond: position, quaternion)."""

    def __init__(self):
        self.points = []
        self.stamped = {}
        self.recording = False
        rospy.Subscriber("/tf", TFMessage, self._on, queue_size=100)

    def _on(self, msg):
        if not self.recording:
            return
        for t in msg.transforms:
            if t.child_frame_id == TCP and t.header.frame_id == BASE:
                tr, r = t.transform.translation, t.transform.rotation
                self.points.append((tr.x, tr.y, tr.z))
                self.stamped[round(t.header.stamp.to_sec(), 6)] = (np.array(self.points[-1]), [r.x, r.y, r.z, r.w])


def pose_goal(frame, xyz, q):
    p = PoseStamped()
    p.header.frame_id = frame
    p.pose.position.x, p.pose.position.y, p.pose.position.z = xyz
    p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w = q
    return p


class RobotCell(Scenario):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_robot_cell")
        cls.tf = tf2_ros.Buffer(cache_time=rospy.Duration(30))
        cls.listener = tf2_ros.TransformListener(cls.tf)
        cls.path = TcpPath()
        cls.clock = SimClock()
        cls.events = Collector("/emulator/events", Event)
        cls.status = Collector("/robot_1/status", RobotStatus)
        cls.move = actionlib.SimpleActionClient("/robot_1/move", MoveAction)
        cls.pick_place = actionlib.SimpleActionClient("/robot_1/pick_place", PickPlaceAction)
        assert cls.move.wait_for_server(rospy.Duration(60)), "no /robot_1/move action server"
        assert cls.pick_place.wait_for_server(rospy.Duration(60))

    def run_move(self, goal, timeout=60):
        self.move.send_goal(goal)
        self.assertTrue(self.move.wait_for_result(rospy.Duration(timeout)), "move did not finish")
        return self.move.get_result()

    def events_of(self, device, name):
        return [event_fields(m) for m in self.events.msgs if m.device == device and m.event == name]

    def step_1_linear_move_is_accurate_and_straight(self):
        start, q = lookup(self.tf, BASE, TCP)
        goal_xyz = start + np.array([0.12, -0.10, -0.08])
        self.path.points = []
        self.path.recording = True
        r = self.run_move(MoveGoal(mode="linear", pose=pose_goal(BASE, goal_xyz, q), speed=0.1))
        time.sleep(0.3)
        self.path.recording = False
        self.assertTrue(r.success, r.message)
        end, q_end = lookup(self.tf, BASE, TCP)
        self.assertLess(np.linalg.norm(end - goal_xyz), 0.0005,
                        "ends %.2f mm off" % (1000 * np.linalg.norm(end - goal_xyz)))
        self.assertLess(math.degrees(angle(q, q_end)), 0.1)
        # the path, as /tf showed it frame by frame, stays within 1 mm of the straight line
        pts = np.array(self.path.points)
        self.assertGreater(len(pts), 100, "the move should span over a hundred frames")
        d = (goal_xyz - start) / np.linalg.norm(goal_xyz - start)
        off = np.linalg.norm(np.cross(pts - start, d), axis=1)
        self.assertLess(off.max(), 0.001, "%.2f mm off the line" % (1000 * off.max()))
        along = (pts - start) @ d
        self.assertGreater(along.max(), np.linalg.norm(goal_xyz - start) - 0.001)

    def step_2_rtde_reports_what_ros_does_while_the_arm_moves(self):
        # each arm's RTDE face (rtde_port, on its own address) read by ur_rtde during a move:
        # the joints as /<robot>/joint_states has them and the tool as /tf has it, frame by frame
        self.assertIsNotNone(rtde_receive, MISSING)
        joints = Collector("/robot_1/joint_states", JointState)
        idle = Collector("/robot_2/joint_states", JointState)
        r, other = rtde_receive.RTDEReceiveInterface("127.0.0.2"), rtde_receive.RTDEReceiveInterface("127.0.0.3")
        try:
            start, q = lookup(self.tf, BASE, TCP)
            goal = pose_goal(BASE, start + [-0.06, 0.05, 0.04], q)
            self.path.stamped = {}
            self.path.recording = True
            self.move.send_goal(MoveGoal(mode="linear", pose=goal, speed=0.1))
            samples = []
            while self.move.simple_state != SimpleGoalState.DONE:
                t = r.getTimestamp()
                sample = (round(t, 6), r.getActualQ(), r.getActualTCPPose())
                if r.getTimestamp() == t:  # not torn by a package arriving between the reads
                    samples.append(sample)
                time.sleep(0.003)
            time.sleep(0.1)
            self.path.recording = False
            self.assertTrue(self.move.get_result().success)
            self.assertLess(np.linalg.norm(np.array(other.getActualQ()) - idle.msgs[-1].position), 1e-9)
        finally:
            r.disconnect()
            other.disconnect()
        by_stamp = {round(m.header.stamp.to_sec(), 6): m.position for m in joints.msgs}
        matched = [s for s in samples if s[0] in by_stamp]
        self.assertGreater(len(matched), 100, "%d of %d samples matched a joint state" % (len(matched), len(samples)))
        moved = 0
        for t, q, pose in matched:
            self.assertLess(np.abs(np.array(q) - by_stamp[t]).max(), 1e-6, t)
            if t not in self.path.stamped:
                continue  # /tf carries what moved: a frame the arm stood still has no tool pose
            xyz, o = self.path.stamped[t]
            self.assertLess(np.linalg.norm(np.array(pose[:3]) - xyz), 1e-6, t)
            rv = np.array(pose[3:])  # the rotation vector, as a quaternion
            a = np.linalg.norm(rv)
            qr = np.append(np.sin(a / 2) * rv / a, np.cos(a / 2))
            self.assertLess(angle(qr, o), 1e-6, t)
            moved += 1
        self.assertGreater(moved, 50, "only %d samples in frames that moved the tool" % moved)

    def step_3_joint_states_and_tf_agree_through_robot_state_publisher(self):
        # robot_state_publisher builds the tree from the URDF the emulator published and the
        # joint_states it sends; the emulator's own /tf must match it link by link
        for link in ("upper_arm_link", "forearm_link", "wrist_3_link", "tcp"):
            mine, qm = lookup(self.tf, BASE, "robot_1/" + link)
            theirs, qt = lookup(self.tf, "rsp/base_link", "rsp/" + link, timeout=20)
            self.assertLess(np.linalg.norm(mine - theirs), 1e-4, link)
            self.assertLess(angle(qm, qt), 1e-3, link)

    def step_4_pick_from_the_tray_and_place_on_the_table(self):
        produce = wait_service("/tray_1_feed/produce", Produce)
        r = produce(workpiece_type="bracket")
        self.assertTrue(r.accepted, r.message)
        name = "workpiece_%d" % r.workpiece_id
        ok = self.events.wait_for(
            lambda ms: any(m.event == "frozen" and event_fields(m).get("workpiece") == r.workpiece_id for m in ms), 20)
        self.assertTrue(ok, "the bracket never came to rest in the tray")
        # frozen into the tray, the workpiece is re-parented on /tf_static, which may come after
        # the event: until then tf has it on its pool body, parked 1000 m below
        deadline = time.time() + 10
        wp, _ = lookup(self.tf, BASE, name)
        while np.linalg.norm(wp) > 10 and time.time() < deadline:
            time.sleep(0.05)
            wp, _ = lookup(self.tf, BASE, name)
        self.assertLess(np.linalg.norm(wp), 10, "tf never showed %s in the tray" % name)
        _, tool_q = lookup(self.tf, BASE, TCP)
        place = lookup(self.tf, BASE, "place_table_1")[0] + np.array([0.0, 0.0, 0.15])  # the table's top, in base
        goal = PickPlaceGoal(pick=pose_goal(BASE, wp + np.array([0, 0, 0.016]), tool_q),
                             place=pose_goal(BASE, place + np.array([0, 0, 0.019]), tool_q),
                             approach_height=0.12, speed=0.25)
        self.pick_place.send_goal(goal)
        self.assertTrue(self.pick_place.wait_for_result(rospy.Duration(90)))
        res = self.pick_place.get_result()
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.workpiece, name)
        time.sleep(1.0)
        at, _ = lookup(self.tf, BASE, name)
        self.assertLess(np.linalg.norm((at - place)[:2]), 0.005, "placed %s, ended %s" % (place, at))
        self.assertAlmostEqual(at[2] - place[2], 0.0, delta=0.01)
        held = self.status.wait_for(lambda ms: ms and ms[-1].held == "", 5)
        self.assertTrue(held)
        self.assertEqual(self.events_of("robot_1", "collision"), [])

    def step_5_watchdog_stops_the_arm_when_the_motion_controller_dies(self):
        start, q = lookup(self.tf, BASE, TCP)
        self.move.send_goal(MoveGoal(mode="linear", pose=pose_goal(BASE, start + np.array([-0.15, 0.1, 0.05]), q),
                                     speed=0.1))
        time.sleep(1.0)  # well into the move
        pid = node_pid("/test_robot_cell", "/motion_controller")
        killed_at = self.clock.now
        os.kill(pid, signal.SIGKILL)
        ok = self.events.wait_for(
            lambda ms: any(m.device == "robot_1" and m.event == "protective_stop" for m in ms), 10)
        self.assertTrue(ok, "no protective stop")
        stop = [m for m in self.events.msgs if m.device == "robot_1" and m.event == "protective_stop"][-1]
        # within one control period (8 ms) plus the 50 ms timeout, plus a frame of delivery
        self.assertLess(stop.sim_time - killed_at, 0.008 + 0.05 + 0.016 + 0.02)
        # where the arm stands from two frames after the stop: the newest /tf when the event
        # came may be a frame older than the stop (two topics, two connections), and the arm
        # still on its way then (0.1 m/s: 0.8 mm a frame; it failed so twice in CI runs)
        after = self.tf.lookup_transform(BASE, TCP, rospy.Time.from_sec(stop.sim_time + 0.016), rospy.Duration(5))
        held = np.array([after.transform.translation.x, after.transform.translation.y,
                         after.transform.translation.z])
        time.sleep(0.5)
        self.assertLess(np.linalg.norm(lookup(self.tf, BASE, TCP)[0] - held), 1e-9,
                        "the arm moved in a protective stop")
        st = self.status.wait_for(lambda ms: ms and ms[-1].mode == "protective_stop", 5)
        self.assertTrue(st)
        # the controller is respawned; after a reset the arm moves again
        self.assertTrue(self.move.wait_for_server(rospy.Duration(60)))
        reset = wait_service("/robot_1/reset", Trigger)
        self.assertTrue(reset().success)
        time.sleep(0.5)
        r = self.run_move(MoveGoal(mode="linear", pose=pose_goal(BASE, held + np.array([0.0, 0.0, 0.05]), q),
                                   speed=0.1))
        self.assertTrue(r.success, r.message)
        self.assertLess(np.linalg.norm(settled(self.tf, BASE, TCP) - (held + np.array([0, 0, 0.05]))), 0.0005)

    def step_6_bad_ros_commands_are_rejected_and_the_plant_runs_on(self):
        # the motion controller may have been respawned by step 5: its goals are lost until then
        self.assertTrue(self.move.wait_for_server(rospy.Duration(60)))
        pub = rospy.Publisher("/robot_2/joint_command", JointTrajectoryPoint, queue_size=1, latch=True)
        status = Collector("/robot_2/status", RobotStatus)
        time.sleep(0.5)
        before = status.msgs[-1].rejected if status.msgs else 0
        pub.publish(JointTrajectoryPoint(positions=[float("nan")] * 6))
        ok = status.wait_for(lambda ms: ms and ms[-1].rejected > before, 5)
        self.assertTrue(ok, "a NaN command was not rejected")
        # the other robot still moves
        start, q = lookup(self.tf, BASE, TCP)
        r = self.run_move(MoveGoal(mode="linear", pose=pose_goal(BASE, start + np.array([0.0, 0.05, 0.0]), q),
                                   speed=0.1))
        self.assertTrue(r.success, r.message)


if __name__ == "__main__":
    rostest.rosrun("emulator", "test_robot_ros", RobotCell)
