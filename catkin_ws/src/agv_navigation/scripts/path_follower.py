#!/usr/bin/python3
"""path_follower: drives one AGV along planned paths and docks it, through the AGV's own
interfaces only (/<agv>/pose in, /<agv>/cmd_vel out), like the AGV controller of a real plant.

  rosrun agv_navigation path_follower.py _agv:=agv_1 [_length:=0.9 _width:=0.6 _speed:=0.6]

Serves ~go (emulator_msgs/GoTo): plans with /planner/plan from where the AGV is to a region (or
a pose), follows the path and docks on the goal within `~tolerance` and `~yaw_tolerance`, and
replies when the AGV reports itself docked there (or why it could not). The steering is
agv_navigation.steering's, for the AGV's `~drive`: omni (pure pursuit on position, the path's
heading for yaw) or differential (a Reeds-Shepp path, leg by leg between its cusps, by pure
pursuit on curvature; a dock that turns on the spot).

Where the AGV is: its localizer's /<agv>/pose (`~localization: pose`, the default), or, for an
AGV without one (its `localizer: false`), an external tracker's sightings fused with the AGV's
odometry (`~localization: tracker`, `~tracker: <agv_tracker device>`; agv_navigation.localization),
the follower then publishing REP 105's map -> <agv>/odom on /tf.

The AGV's safety scanner (/<agv>/safety) is obeyed as well as felt: in a warning the follower
asks for at most `~warning_speed`; while the protective field holds the AGV the trip waits
(its time does not run) for up to `~safety_timeout` s, then gives up.

With ~traffic, the path is planned clear of the AGVs that stand still (/traffic_manager/parked)
and reserved before the AGV moves; a reservation not granted within ~reserve_timeout s (another
AGV parked on the path meanwhile, or a long queue) is given up and the trip planned again, up
to ~attempts times.
"""
import math
import threading
import time

import rospy
import tf2_ros
from emulator_msgs.lockstep import LockstepClient, due
from emulator_msgs.msg import TrackedPoses
from emulator_msgs.srv import GoTo, GoToResponse, Parked, PlanPath, PlanPathRequest, Release, Reserve
from geometry_msgs.msg import Pose2D, PoseStamped, TransformStamped, Twist, Vector3
from nav_msgs.msg import Odometry
from std_msgs.msg import Bool, String

from agv_navigation.localization import TrackerOdometry
from agv_navigation.steering import trip, wrap, yaw_of


class Follower:
    def __init__(self):
        self.agv = rospy.get_param("~agv")
        self.length = rospy.get_param("~length", 0.9)
        self.width = rospy.get_param("~width", 0.6)
        self.speed = rospy.get_param("~speed", 0.6)
        self.lookahead = rospy.get_param("~lookahead", 0.5)
        self.tolerance = rospy.get_param("~tolerance", 0.01)
        self.yaw_tolerance = rospy.get_param("~yaw_tolerance", 0.01)
        self.rate_hz = rospy.get_param("~rate", 20.0)
        # the AGV's drive, as its device is configured: omni (vx, vy, wz) or differential (no vy),
        # and the yaw rate, acceleration and yaw acceleration it can follow
        self.drive_kind = rospy.get_param("~drive", "omni")
        if self.drive_kind not in ("omni", "differential"):
            raise ValueError("~drive must be omni or differential, not %r" % (self.drive_kind,))
        self.max_wz = rospy.get_param("~max_wz", 1.0)
        self.max_accel = rospy.get_param("~max_accel", 0.5)
        self.max_alpha = rospy.get_param("~max_alpha", 1.0)
        self.pose = None
        self.pose_stamp = None    # sim time of the newest /<agv>/pose
        self.pose_period = None   # the shortest time seen between two of them: the localizer's period
        self.pose_late = False    # the last wait for a pose timed out (a dropout): none awaited until one comes
        self.pose_cond = threading.Condition()
        self.docked = ""
        self.bumper = False
        self.lock = threading.Lock()
        self.lock_fuser = threading.Lock()  # the odometry's and the tracker's callbacks both feed it
        self.cmd = rospy.Publisher("/%s/cmd_vel" % self.agv, Twist, queue_size=1)
        self.localization = rospy.get_param("~localization", "pose")
        if self.localization == "pose":
            rospy.Subscriber("/%s/pose" % self.agv, PoseStamped, self.on_pose, queue_size=1)
        elif self.localization == "tracker":
            self.fuser = TrackerOdometry(gain=rospy.get_param("~tracker_gain", 0.5))
            self.tf = tf2_ros.TransformBroadcaster()
            rospy.Subscriber("/%s/odom" % self.agv, Odometry, self.on_odom, queue_size=20)
            rospy.Subscriber("/%s/poses" % rospy.get_param("~tracker"), TrackedPoses, self.on_tracked,
                             queue_size=20)
        else:
            raise ValueError("~localization must be pose or tracker, not %r" % (self.localization,))
        self.safety = "clear"
        self.warning_speed = rospy.get_param("~warning_speed", 0.3)
        self.safety_timeout = rospy.get_param("~safety_timeout", 60.0)
        rospy.Subscriber("/%s/safety" % self.agv, String, lambda m: setattr(self, "safety", m.data))
        rospy.Subscriber("/%s/docked" % self.agv, String, lambda m: setattr(self, "docked", m.data))
        rospy.Subscriber("/%s/bumper" % self.agv, Bool, lambda m: setattr(self, "bumper", m.data))
        rospy.wait_for_service("/planner/plan")
        self.plan = rospy.ServiceProxy("/planner/plan", PlanPath, persistent=False)
        self.traffic = rospy.get_param("~traffic", False)  # reserve the path with /traffic_manager first
        self.reserve_timeout = rospy.get_param("~reserve_timeout", 20.0)
        self.attempts = rospy.get_param("~attempts", 6)
        if self.traffic:
            rospy.wait_for_service("/traffic_manager/reserve")
            self.reserve = rospy.ServiceProxy("/traffic_manager/reserve", Reserve)
            self.release = rospy.ServiceProxy("/traffic_manager/release", Release)
            self.parked = rospy.ServiceProxy("/traffic_manager/parked", Parked)
            # where this AGV stands is held from the start: one that never moves is an obstacle too
            self.hold_where_it_stands()
        # in free mode the emulator waits for each of the cycles that drive (not for one between
        # trips). ~cycle_clock: the clock the cycles run on when the emulator does not tell them
        # over UDP (every frame's: /emulator/clock where the scene thins /clock; rospy's own time
        # is read only between trips)
        self.lockstep = LockstepClient(rospy.get_name(), 1.0 / self.rate_hz, rospy.get_param("~cycle_clock", "/clock"))
        self.next_cycle = 0.0  # sim time of the next control cycle of a trip
        self.cycle_time = None  # sim time of the cycle running now (None between trips)
        rospy.Service("~go", GoTo, self.on_go)

    def wait_for_pose(self):
        while self.pose is None and not rospy.is_shutdown():
            rospy.sleep(0.05)
        return self.pose

    def hold_where_it_stands(self):
        x, y, yaw = self.wait_for_pose()
        self.release(agv=self.agv, at=Pose2D(x, y, yaw), length=self.length, width=self.width)

    def on_pose(self, m):
        stamp = m.header.stamp.to_sec()
        with self.pose_cond:
            if self.pose_stamp is not None and stamp < self.pose_stamp:
                self.pose_period = None  # the clock went back (a restarted emulator)
            elif self.pose_stamp is not None and stamp > self.pose_stamp:
                gap = stamp - self.pose_stamp
                self.pose_period = gap if self.pose_period is None else min(self.pose_period, gap)
            self.pose = (m.pose.position.x, m.pose.position.y, yaw_of(m.pose.orientation))
            self.pose_stamp = stamp
            self.pose_late = False
            self.pose_cond.notify_all()

    def wait_for_pose_of(self, t, timeout=0.05):
        """Waits (up to `timeout` s of wall time) for the pose the AGV's localizer published in the
        frame at sim time t, if its period says it published one then. The cycle is told it is due
        by one way (the emulator's datagram, or its clock) and the pose comes by another (its own
        TCP connection), so the wakeup may come first; steering from the pose a period old would
        make the run depend on which came first."""
        if self.localization != "pose":
            return
        end = time.monotonic() + timeout
        with self.pose_cond:
            while not self.pose_late and self.pose_period is not None and \
                    self.pose_stamp + self.pose_period <= t + 1e-6 and not rospy.is_shutdown():
                rest = end - time.monotonic()
                if rest <= 0:
                    self.pose_late = True  # no pose (the localizer's dropout?): steer on the last one
                    break
                self.pose_cond.wait(rest)

    def on_odom(self, m):
        p = m.pose.pose
        with self.lock_fuser:
            est = self.fuser.on_odometry(m.header.stamp.to_sec(), (p.position.x, p.position.y, yaw_of(p.orientation)))
            c = self.fuser.correction
        if est is None:
            return
        self.pose = est
        t = TransformStamped()  # REP 105: map -> odom, from what the tracker says
        t.header.stamp = m.header.stamp
        t.header.frame_id = "map"
        t.child_frame_id = m.header.frame_id
        t.transform.translation.x, t.transform.translation.y = c[0], c[1]
        t.transform.rotation.z, t.transform.rotation.w = math.sin(c[2] / 2), math.cos(c[2] / 2)
        self.tf.sendTransform(t)

    def on_tracked(self, m):
        for seen in m.poses:
            if seen.agv == self.agv:
                p = seen.pose.pose
                with self.lock_fuser:
                    self.fuser.on_sighting(m.header.stamp.to_sec(), (p.position.x, p.position.y, yaw_of(p.orientation)))

    def send(self, vx, vy, wz):
        self.cmd.publish(Twist(linear=Vector3(vx, vy, 0), angular=Vector3(0, 0, wz)))

    def on_go(self, req):
        with self.lock:  # one trip at a time
            t0 = rospy.get_time()
            try:
                ok, msg = self.go(req)
            finally:
                self.send(0, 0, 0)
            return GoToResponse(success=ok, message=msg, duration=rospy.get_time() - t0)

    def plan_from_here(self, req, obstacles):
        x, y, yaw = self.wait_for_pose()
        pr = PlanPathRequest(start=Pose2D(x, y, yaw), goal=req.goal, goal_region=req.region, length=self.length,
                             width=self.width, differential=self.drive_kind == "differential", time_limit=2.0,
                             obstacles=obstacles)
        return self.plan(pr)

    def go(self, req):
        if not self.traffic:
            plan = self.plan_from_here(req, [])
            if not plan.success:
                return False, "no plan: " + plan.message
            return self.follow(req, plan)
        why = ""
        for attempt in range(self.attempts):
            if rospy.is_shutdown():
                break
            if attempt:
                rospy.logwarn("%s: %s; planning again (%d of %d)", self.agv, why, attempt + 1, self.attempts)
                rospy.sleep(1.0)
            parked = self.parked(agv=self.agv)
            plan = self.plan_from_here(req, parked.parked)
            if not plan.success:
                why = "no way past %s: %s" % (", ".join(sorted(set(parked.agvs))) or "the floor", plan.message)
                continue
            r = self.reserve(agv=self.agv, path=plan.path, length=self.length, width=self.width,
                             timeout=self.reserve_timeout)
            if not r.granted:
                why = "traffic manager: " + r.message
                continue
            try:
                return self.follow(req, plan)
            finally:
                x, y, yaw = self.pose
                self.release(agv=self.agv, at=Pose2D(x, y, yaw), length=self.length, width=self.width)
        return False, why

    def now(self):
        """Sim time: the running cycle's in a trip (rospy's may be a thinned /clock's), else rospy's."""
        return rospy.get_time() if self.cycle_time is None else self.cycle_time

    def tick(self):
        """The end of a control cycle: the next is due one period after this one's (one period
        from now if that has passed); in free mode the emulator waits for it."""
        period = 1.0 / self.rate_hz
        now = self.now()
        self.next_cycle += period
        if due(self.next_cycle, now):
            self.next_cycle = now + period
        self.lockstep.cycle_done(self.next_cycle, now=now)
        self.cycle_time = self.lockstep.wait_cycle(self.next_cycle)
        if self.cycle_time is not None:
            self.wait_for_pose_of(self.cycle_time)

    def follow(self, req, plan):
        try:
            return self.drive(req, plan)
        finally:
            self.cycle_time = None
            self.lockstep.leave()  # not waited for while it plans, waits for cells, or stands

    def drive(self, req, plan):
        path = [(p.pose.position.x, p.pose.position.y, yaw_of(p.pose.orientation)) for p in plan.path.poses]
        goal = (plan.goal.x, plan.goal.y, plan.goal.theta)
        steer = trip(self.drive_kind, path, goal, self.speed, self.lookahead, self.tolerance,
                     max_wz=self.max_wz, max_accel=self.max_accel, max_alpha=self.max_alpha)
        # time to drive the path at a fifth of the speed, turns on the spot and the dock, counted
        # in control cycles, not read off the clock: joining a free-mode world that ran on
        # unwaited, this node's clock can lag it by a backlog of /clock messages, and the jump
        # when it catches up is not time the trip had
        cycles_left = int((30 + 5 * len(path) * 0.05 / max(self.speed, 0.05)) * self.rate_hz)
        held_left = int(self.safety_timeout * self.rate_hz)
        settled = 0
        while not rospy.is_shutdown():
            if self.bumper:
                return False, "the bumper was pressed" + (" while docking" if steer.docking else "")
            if self.safety == "protective":  # the AGV's own stop holds it: the trip waits
                held_left -= 1
                if held_left < 0:
                    return False, "held by its protective field for %.0f s" % self.safety_timeout
                self.send(0, 0, 0)
                self.tick()
                continue
            cycles_left -= 1
            if cycles_left < 0:
                return False, "timed out " + ("docking" if steer.docking else "following the path")
            x, y, yaw = self.pose
            if steer.docking and math.hypot(goal[0] - x, goal[1] - y) < self.tolerance and \
                    abs(wrap(goal[2] - yaw)) < self.yaw_tolerance:
                self.send(0, 0, 0)
                settled += 1
                if settled > self.rate_hz * 0.5:
                    break
            else:
                settled = 0
                vx, vy, wz = steer.command(self.pose)
                v = math.hypot(vx, vy)
                if self.safety == "warning" and v > self.warning_speed:  # as the AGV will cap it
                    vx, vy = vx * self.warning_speed / v, vy * self.warning_speed / v
                self.send(vx, vy, wz)
            self.tick()
        # the AGV itself says where it is docked
        end = self.now() + 3
        while self.now() < end and not rospy.is_shutdown():
            if req.region and self.docked == req.region:
                return True, "docked in %s" % req.region
            if not req.region and math.hypot(goal[0] - self.pose[0], goal[1] - self.pose[1]) < self.tolerance * 2:
                return True, "at the goal"
            self.tick()
        return False, "stopped at the goal but the AGV reports docked=%r" % self.docked


if __name__ == "__main__":
    rospy.init_node("path_follower")
    Follower()
    rospy.spin()
