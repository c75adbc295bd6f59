#!/usr/bin/python3
"""The motion controller node: one process, many arms, one control loop at ~rate.

Per arm, actionlib servers /<robot>/move (Move) and /<robot>/pick_place (PickPlace). Their
callbacks plan (inverse kinematics, the line checked end to end) and queue motions; the control
cycle alone talks to the robots, over each one's UDP protocol (see loop()).

Parameters: ~robots (list of {name, udp_port, udp_host, urdf, base_link, tool_link}), ~rate
(125 Hz), ~lockstep_idle (s, default 0: see loop()), and the default speeds (see the package
README).
"""
import json
import sys
import threading
import time

import numpy as np
import rospy
import actionlib
import tf2_ros
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger

from motion_control.msg import (MoveAction, MoveFeedback, MoveResult, PickPlaceAction, PickPlaceFeedback,
                                PickPlaceResult)
from motion_control.controller import Arm, Busy, JointDataController, Motion
from motion_control.kinematics import Chain
from motion_control.planning import Unreachable, joint_move, linear_move, pose_ik
from motion_control.pose_msgs import matrix_to_pose, pose_to_matrix, transform_to_matrix
from motion_control.stream_clock import StreamClock, run_on_stream
from emulator_msgs.lockstep import LockstepClient, due


class Limits:
    """The node's default and maximum speeds, from its parameters."""

    def __init__(self):
        self.linear_speed = rospy.get_param("~linear_speed", 0.25)          # m/s
        self.max_linear_speed = rospy.get_param("~max_linear_speed", 1.0)
        self.linear_accel = rospy.get_param("~linear_accel", 1.0)           # m/s^2
        self.angular_speed = rospy.get_param("~angular_speed", 1.0)         # rad/s of the tool
        self.angular_accel = rospy.get_param("~angular_accel", 2.0)
        self.joint_speed = rospy.get_param("~joint_speed", 1.0)             # rad/s
        self.joint_accel = rospy.get_param("~joint_accel", 2.0)             # rad/s^2

    def linear(self, asked):
        v = self.linear_speed if asked <= 0 else min(asked, self.max_linear_speed)
        # the tool turns in proportion when asked for a faster or slower move than the default
        k = v / self.linear_speed
        return v, self.linear_accel, self.angular_speed * k, self.angular_accel * k

    def joint(self, asked):
        return self.joint_speed if asked <= 0 else asked, self.joint_accel


class RobotServers:
    """One arm's action servers: plan a goal, queue it, wait for the control loop to finish it."""

    def __init__(self, node, arm, base_link):
        self.node, self.arm, self.name = node, arm, arm.name
        self.base_frames = ("", base_link, "%s/%s" % (arm.name, base_link))
        self.base_tf_frame = "%s/%s" % (arm.name, base_link)
        self.held = ""
        rospy.Subscriber("/%s/gripper/state" % self.name, String, self._on_gripper_state, queue_size=1)
        self.joint_state_sub = rospy.Subscriber("/%s/joint_states" % self.name, JointState,
                                                self._on_joint_state, queue_size=1)
        self.move_server = actionlib.SimpleActionServer("/%s/move" % self.name, MoveAction, self.execute_move, False)
        self.pick_server = actionlib.SimpleActionServer("/%s/pick_place" % self.name, PickPlaceAction,
                                                        self.execute_pick_place, False)
        self.move_server.start()
        self.pick_server.start()

    def _on_gripper_state(self, msg):
        self.held = msg.data

    def _on_joint_state(self, msg):
        # only to know where the arm is before the first command (the UDP protocol answers
        # commands, it does not volunteer states); after that the UDP state rules, and a hundred
        # arms' joint_states at the emulator's frame rate would only cost
        index = {n: i for i, n in enumerate(msg.name)}
        try:
            q = [msg.position[index[n]] for n in self.arm.chain.names]
        except KeyError:
            rospy.logwarn_once("%s/joint_states lacks joints of %s" % (self.name, self.arm.chain.names))
            return
        self.node.controller.seed(self.name, q)
        sub = getattr(self, "joint_state_sub", None)     # None if this came before the assignment
        if sub is not None:
            sub.unregister()

    # --- goals to base-frame poses ---------------------------------------------------------------

    def base_pose(self, stamped, what="pose"):
        t = pose_to_matrix(stamped.pose)
        if not np.all(np.isfinite(t)):
            raise Unreachable("the %s is not finite" % what)
        o = stamped.pose.orientation
        if abs(np.linalg.norm([o.x, o.y, o.z, o.w]) - 1.0) > 1e-3:
            raise Unreachable("the %s's orientation is not a unit quaternion" % what)
        frame = stamped.header.frame_id.lstrip("/")
        if frame in self.base_frames:
            return t
        try:
            tf = self.node.tf_buffer().lookup_transform(self.base_tf_frame, frame, rospy.Time(0), rospy.Duration(2.0))
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException) as e:
            raise Unreachable("no transform from '%s' to '%s': %s" % (frame, self.base_tf_frame, e))
        return transform_to_matrix(tf) @ t

    # --- planning: each raises Unreachable or Busy with the reason --------------------------------

    def plan_linear(self, target, speed):
        q0 = self.node.controller.commanded(self.name)
        v, a, w, alpha = self.node.limits.linear(speed)
        move, _ = linear_move(self.arm.chain, q0, target, v, a, w, alpha)
        return Motion(move, target), q0

    def plan_joint(self, q_goal, speed, target=None):
        q0 = self.node.controller.commanded(self.name)
        v, a = self.node.limits.joint(speed)
        return Motion(joint_move(self.arm.chain, q0, q_goal, v, a), target), q0

    def plan_joint_to_pose(self, target, speed):
        q0 = self.node.controller.commanded(self.name)
        return self.plan_joint(pose_ik(self.arm.chain, q0, target), speed, target)

    def plan_transit(self, target, speed):
        """To a pose far away: a straight line if the arm can follow it, else a joint move."""
        try:
            return self.plan_linear(target, speed)
        except Unreachable:
            return self.plan_joint_to_pose(target, 0.0)

    # --- running a planned motion to its end ----------------------------------------------------

    def run(self, planned, server, feedback=None):
        """Queue a motion and wait for it; returns it ended. Preemption brakes it."""
        motion, q0 = planned
        self.node.controller.start(self.name, motion, q0)
        last_feedback = 0.0
        while not motion.done.wait(0.02):
            if rospy.is_shutdown():
                self.node.controller.cancel(motion)
                motion.done.wait(2.0)
                break
            if server.is_preempt_requested():
                self.node.controller.cancel(motion)
            if feedback is not None and time.monotonic() - last_feedback > 0.1:
                last_feedback = time.monotonic()
                feedback(motion)
        return motion

    def move_feedback(self, motion):
        tool = motion.tool
        if tool is None and motion.q is not None:
            tool = self.arm.chain.fk(motion.q)[0]
        if tool is not None:
            self.move_server.publish_feedback(MoveFeedback(progress=motion.progress, tool=matrix_to_pose(tool)))

    def execute_move(self, goal):
        result = MoveResult(success=False, position_error=float("nan"), angle_error=float("nan"))
        try:
            if goal.mode == "linear":
                target = self.arm.chain.fk(goal.joints)[0] if len(goal.joints) else self.base_pose(goal.pose)
                planned = self.plan_linear(target, goal.speed)
            elif goal.mode == "joint":
                if len(goal.joints):
                    planned = self.plan_joint(goal.joints, goal.speed)
                else:
                    planned = self.plan_joint_to_pose(self.base_pose(goal.pose), goal.speed)
            else:
                raise Unreachable("mode '%s' is neither 'linear' nor 'joint'" % goal.mode)
            motion = self.run(planned, self.move_server, self.move_feedback)
        except Unreachable as e:
            result.message = "%s: goal refused: %s" % (self.name, e)
            rospy.logwarn(result.message)
            self.move_server.set_aborted(result, result.message)
            return
        except Busy as e:
            result.message = "goal refused: %s" % e
            self.move_server.set_aborted(result, result.message)
            return
        result.success, result.message = bool(motion.success), motion.message
        result.position_error, result.angle_error = motion.position_error, motion.angle_error
        if motion.cancelled:
            self.move_server.set_preempted(result, result.message)
        elif motion.success:
            self.move_server.set_succeeded(result, result.message)
        else:
            rospy.logwarn(result.message)
            self.move_server.set_aborted(result, result.message)

    def execute_pick_place(self, goal):
        result = PickPlaceResult(success=False)
        server = self.pick_server

        def phase(name):
            server.publish_feedback(PickPlaceFeedback(phase=name))

        def fail(message, preempted=False):
            result.message = "%s: pick_place %s" % (self.name, message)
            rospy.logwarn(result.message)
            (server.set_preempted if preempted else server.set_aborted)(result, result.message)

        try:
            pick = self.base_pose(goal.pick, "pick pose")
            place = self.base_pose(goal.place, "place pose")
        except Unreachable as e:
            return fail("refused: %s" % e)
        h = goal.approach_height if goal.approach_height > 0 else 0.1
        above = np.eye(4)
        above[2, 3] = h                 # along the base's z (upright on the floor: the world's z)
        above_pick, above_place = above @ pick, above @ place
        # the whole job is checked before the arm moves: each pose by itself, and the two
        # descents as lines (the transits are checked again from where the arm really is)
        chain = self.arm.chain
        try:
            q0 = self.node.controller.commanded(self.name)
        except Busy as e:
            return fail("refused: %s" % e)
        for label, top, bottom in (("pick", above_pick, pick), ("place", above_place, place)):
            try:
                linear_move(chain, pose_ik(chain, q0, top), bottom, *self.node.limits.linear(goal.speed))
            except Unreachable as e:
                return fail("refused: the %s (or %.3f m above it): %s" % (label, h, e))

        steps = [("transit_to_pick", lambda: self.plan_transit(above_pick, goal.speed)),
                 ("descend_to_pick", lambda: self.plan_linear(pick, goal.speed)),
                 ("grasp", "grasp"),
                 ("lift", lambda: self.plan_linear(above_pick, goal.speed)),
                 ("transit_to_place", lambda: self.plan_transit(above_place, goal.speed)),
                 ("descend_to_place", lambda: self.plan_linear(place, goal.speed)),
                 ("release", "release"),
                 ("retreat", lambda: self.plan_linear(above_place, goal.speed))]
        for name, step in steps:
            if server.is_preempt_requested():
                return fail("cancelled before %s" % name, preempted=True)
            phase(name)
            if step in ("grasp", "release"):
                ok, message = self.gripper(step)
                if not ok:
                    return fail("%s failed: %s" % (step, message))
                if step == "grasp":
                    result.workpiece = self._held_after_grasp(message)
                continue
            try:
                motion = self.run(step(), server)
            except (Unreachable, Busy) as e:
                return fail("%s refused: %s" % (name, e))
            if motion.cancelled:
                return fail("cancelled during %s" % name, preempted=True)
            if not motion.success:
                return fail("%s failed: %s" % (name, motion.message))
        result.success = True
        result.message = "%s: placed %s" % (self.name, result.workpiece or "the workpiece")
        server.set_succeeded(result, result.message)

    def gripper(self, what):
        service = "/%s/gripper/%s" % (self.name, what)
        try:
            rospy.wait_for_service(service, timeout=2.0)
            reply = rospy.ServiceProxy(service, Trigger)()
        except (rospy.ROSException, rospy.ServiceException) as e:
            return False, "%s: %s" % (service, e)
        return reply.success, reply.message

    def _held_after_grasp(self, message):
        # the latched gripper/state names the workpiece; it may arrive a moment after the reply
        deadline = time.monotonic() + 0.5
        while not self.held and time.monotonic() < deadline and not rospy.is_shutdown():
            time.sleep(0.01)
        return self.held or message


class MotionControllerNode:

    def __init__(self):
        self.rate = float(rospy.get_param("~rate", 125.0))
        self.limits = Limits()
        self._tf_buffer = None
        self.tf_lock = threading.Lock()
        chains, arms, bases = {}, [], {}
        for spec in rospy.get_param("~robots", []):
            arm, base = self.make_arm(spec, chains)
            arms.append(arm)
            bases[arm.name] = base
        if not arms:
            rospy.logwarn("~robots is empty: nothing to control")
        # ~abort_lag: how far (rad) the arm may lag its commands before a move is aborted
        self.controller = JointDataController(arms, 1.0 / self.rate, abort_lag=rospy.get_param("~abort_lag", 0.1))
        self.cycles = self.late = self.missed = 0
        self.cycle_time_max = self.cycle_time_sum = 0.0
        self.stats_pub = rospy.Publisher("~stats", String, queue_size=1)
        # actionlib gives every action server a status timer of its own; on sim time each of
        # them wakes at every /clock (eight of them took a sixth of this process's CPU in free
        # mode). One thread on the wall clock publishes all the servers' status instead.
        self.status_rate = float(rospy.get_param("~actionlib_status_frequency", 5.0))
        rospy.set_param("~actionlib_status_frequency", 0.0)
        self.servers = [RobotServers(self, arm, bases[arm.name]) for arm in arms]
        threading.Thread(target=self.publish_action_status, name="action_status", daemon=True).start()
        rospy.loginfo("motion controller: %d robots at %.0f Hz: %s", len(arms), self.rate,
                      ", ".join(a.name for a in arms))

    def make_arm(self, spec, chains):
        name = spec["name"]
        base, tool = spec.get("base_link", "base_link"), spec.get("tool_link", "tcp")
        if "urdf" in spec:
            with open(spec["urdf"]) as f:
                text = f.read()
        else:
            param = "/%s/robot_description" % name
            deadline = time.monotonic() + 30.0
            while not rospy.has_param(param):
                if time.monotonic() > deadline or rospy.is_shutdown():
                    raise RuntimeError("%s: no 'urdf' given and no %s parameter" % (name, param))
                time.sleep(0.1)
            text = rospy.get_param(param)
        key = (text, base, tool)
        if key not in chains:           # arms of one model share a chain: they are batched together
            chains[key] = Chain.from_urdf(text, base, tool)
        chain = chains[key]
        if "udp_port" not in spec:
            raise RuntimeError("%s: 'udp_port' is required" % name)
        return Arm(name, chain, (spec.get("udp_host", "127.0.0.1"), spec["udp_port"])), base

    def publish_action_status(self):
        if self.status_rate <= 0:
            return
        servers = [srv.action_server for r in self.servers for srv in (r.move_server, r.pick_server)]
        while not rospy.is_shutdown():
            time.sleep(1.0 / self.status_rate)
            for server in servers:
                server.publish_status_async(None)

    def tf_buffer(self):
        """/tf is listened to from the first goal given in a frame other than the arm's base: the
        whole plant's /tf, deserialized in Python, cost more than the control loop itself."""
        with self.tf_lock:
            if self._tf_buffer is None:
                self._tf_buffer = tf2_ros.Buffer()
                self._tf_listener = tf2_ros.TransformListener(self._tf_buffer)
            return self._tf_buffer

    def loop(self):
        """The control loop on ROS time (sim time under /use_sim_time). A cycle that starts more
        than one period late is counted late, and the periods it skipped as missed: it never
        runs catch-up cycles (they would send stale targets in a burst).

        Under sim time the cycles run in the thread that receives /clock, as soon as a clock
        makes one due: waking this thread from that one cost a thread switch and a handover of
        the interpreter every cycle, on the path every free-mode frame waits on. On the wall
        clock (realtime, or a real plant) this thread runs the cycles, locked to the robots'
        state stream (motion_control.stream_clock): each starts as the robots' answers to the
        last one come in, so that its commands reach them before their next frame begins."""
        self.period = 1.0 / self.rate
        # free mode waits for every cycle while an arm moves; with none moving, for one cycle in
        # ~lockstep_idle s (below the robots' watchdog): holding arms need no 125 Hz
        self.idle_wait = float(rospy.get_param("~lockstep_idle", 0.0))
        self.stream_offset = float(rospy.get_param("~stream_offset", 0.0))
        # on the wall clock a cycle sends what the one before computed, then computes the next:
        # its commands leave as the robots' answers come in, however long the computing takes
        self.ahead = self.period if bool(rospy.get_param("~compute_ahead", True)) else None
        StreamClock(self.period, self.stream_offset)  # a bad ~stream_offset stops the node here, named
        # under sim time the cycles run on this clock (every frame's; rospy's own /clock may be
        # thinned), unless the emulator tells the cycles over UDP (cycle_on_dues)
        self.cycle_clock = rospy.get_param("~cycle_clock", "/clock")
        self.lockstep = LockstepClient(rospy.get_name(), self.period, self.cycle_clock)
        self.stats_every = max(1, int(round(self.rate)))
        while not rospy.is_shutdown() and rospy.get_time() == 0.0:
            self.lockstep.cycle_done()  # here: a free-mode emulator waiting for us may start
            time.sleep(0.01)            # sim time not yet received
        self.next_t = rospy.get_time()
        if rospy.get_param("/use_sim_time", False):
            self.cycle_lock = threading.Lock()
            self.lockstep.resolve()
            self.on_time(rospy.get_time())  # the cycle due now: the next clock may wait for its ack
            if self.lockstep.udp is not None:
                self.cycle_on_dues()        # returns if the acks fall back to /lockstep
            rospy.Subscriber(self.cycle_clock, Clock, lambda m: self.on_time(m.clock.to_sec()), tcp_nodelay=True)
            return

        def on_cycle(now, late, skipped):
            self.late += late
            self.missed += skipped
            self.run_cycle(now, self.ahead)
        run_on_stream(self.controller, self.period, on_cycle, lambda: not rospy.is_shutdown(), now=rospy.get_time,
                      offset=self.stream_offset, sends_first=self.ahead is not None)

    def cycle_on_dues(self):
        """Free mode with lockstep over UDP: the emulator says when a cycle is due (the frame's sim
        time, in one datagram), and the cycle's ack goes back the same way; no /clock, no ROS topic
        on the path every frame waits on. (A second without a word sends the ack again; acks that
        fall back to /lockstep end this loop, and the cycles go on on the clock.)"""
        while not rospy.is_shutdown() and self.lockstep.udp is not None:
            now = self.lockstep.wait_due(1.0)
            if now is None:
                continue
            if not self.on_time(now):  # a due with no cycle (the clock went back): say where we are
                self.lockstep.cycle_done(self.next_t, now=now, wake=self.next_t)

    def on_time(self, now):
        """Runs the cycles due at `now`; how many ran."""
        ran = 0
        with self.cycle_lock:  # the first call comes from loop(), the others from /clock's thread
            if now < self.next_t - 1.0:  # time went backwards (the emulator restarted): start over
                self.next_t = now
            while due(self.next_t, now) and not rospy.is_shutdown():
                behind = now - self.next_t
                if behind > self.period:
                    self.late += 1
                    skipped = int(behind / self.period)
                    self.missed += skipped
                    self.next_t += skipped * self.period
                self.next_t += self.period
                self.run_cycle(now)
                ran += 1
        return ran

    def run_cycle(self, now, ahead=None):
        """One control cycle at ROS time `now`, then the ack that lets free mode go on (which
        waits for the cycle's commands anyway: under sim time they are computed, then sent)."""
        wall = time.perf_counter()
        self.controller.cycle(now, ahead)
        spent = time.perf_counter() - wall
        self.cycles += 1
        self.cycle_time_sum += spent
        self.cycle_time_max = max(self.cycle_time_max, spent)
        moving = self.idle_wait <= 0 or self.controller.moving()
        # told of every cycle (wake), waited for in every one only while an arm moves
        self.lockstep.cycle_done(self.next_t if moving else now + self.idle_wait, now=now, wake=self.next_t)
        if self.cycles % self.stats_every == 0:
            self.publish_stats()

    def publish_stats(self):
        self.stats_pub.publish(String(data=json.dumps({
            "rate": self.rate, "cycles": self.cycles, "late": self.late, "missed": self.missed,
            "cycle_ms_mean": 1e3 * self.cycle_time_sum / max(self.cycles, 1),
            "cycle_ms_max": 1e3 * self.cycle_time_max,
            "robots": self.controller.stats()}, sort_keys=True)))


def main():
    rospy.init_node("motion_controller")
    # the control loop must get the interpreter back quickly from the planning threads: at the
    # default 5 ms a cycle could wait most of a period for the GIL
    sys.setswitchinterval(0.0005)
    node = MotionControllerNode()
    loop = threading.Thread(target=node.loop, name="control_loop", daemon=True)
    loop.start()
    rospy.spin()
    loop.join(timeout=2.0)


if __name__ == "__main__":
    main()
