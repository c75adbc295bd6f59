"""What every production controller shares: the plant's configuration (the taught stations,
models/demonstrator/stations.yaml, and the order list), poses, and small clients of the
device reservations and of the robots' motion control. Nothing here reads the emulator."""
import math
import threading

import numpy as np
import rospy
import yaml
from geometry_msgs.msg import PoseStamped
from motion_control.pose_msgs import (  # noqa: F401 (re-exported)
    matrix_to_pose as matrix_pose, pose_to_matrix as pose_matrix)


def load_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f)


def stations():
    return load_yaml(rospy.get_param("/plant/stations"))


def find(items, name):
    for it in items:
        if it["name"] == name:
            return it
    raise KeyError("no station '%s' in the plant configuration" % name)


# --- poses ------------------------------------------------------------------------------------
def yaw_matrix(x, y, z, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0, x], [s, c, 0, y], [0, 0, 1, z], [0, 0, 0, 1.0]])


# The tool pointing straight down, as the arms' home configuration holds it (base frame).
TOOL_DOWN = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def tool_down(base_frame, xyz):
    t = np.eye(4)
    t[:3, :3] = TOOL_DOWN
    t[:3, 3] = xyz
    ps = PoseStamped()
    ps.header.frame_id = base_frame
    ps.pose = matrix_pose(t)
    return ps


# --- services of other controllers -------------------------------------------------------------
class Peer:
    """A service of another controller, called so that its restart (killed, respawned) is
    waited out rather than fatal: a call that cannot connect is retried for `patience` s."""

    def __init__(self, name, cls, patience=120.0):
        self.name, self.cls, self.patience = name, cls, patience

    def __call__(self, *args, **kwargs):
        end = rospy.get_time() + self.patience
        while True:
            try:
                rospy.wait_for_service(self.name, timeout=5.0)
                return rospy.ServiceProxy(self.name, self.cls)(*args, **kwargs)
            except (rospy.ServiceException, rospy.ROSException) as e:
                if rospy.is_shutdown() or rospy.get_time() > end:
                    raise
                rospy.logwarn("%s unreachable (%s): waiting for it", self.name, e)
                rospy.sleep(1.0)


# --- device reservations ----------------------------------------------------------------------
class Reservations:
    """Client of the reservations node: `with res.hold("tt_1"):` keeps the device for this
    controller; waiting is first come, first served."""

    def __init__(self, owner):
        from production_control.srv import Release, Reserve
        self.owner = owner
        rospy.wait_for_service("/reservations/reserve")
        self._reserve = rospy.ServiceProxy("/reservations/reserve", Reserve)
        self._release = rospy.ServiceProxy("/reservations/release", Release)

    def reserve(self, device, timeout=0.0):
        r = self._reserve(device=device, owner=self.owner, timeout=timeout)
        if not r.granted:
            raise RuntimeError("%s: %s not granted: %s" % (self.owner, device, r.message))

    def release(self, device):
        self._release(device=device, owner=self.owner)

    def hold(self, device, timeout=0.0):
        res = self

        class Held:
            def __enter__(self):
                res.reserve(device, timeout)
                return self

            def __exit__(self, *exc):
                res.release(device)
                return False

        return Held()


# --- robots -------------------------------------------------------------------------------------
class ActionCall:
    """Sends an action goal and waits for its result. Not actionlib's SimpleActionClient: it
    tracks one goal handle in a field assigned after send_goal returns, so a transition that
    comes first (a goal refused at once) is dropped with "Got a transition callback on a goal
    handle that we're not tracking", and a dropped DONE left wait_for_result waiting for good."""

    def __init__(self, name, action_cls):
        import actionlib
        self.name = name
        self.client = actionlib.ActionClient(name, action_cls)

    def wait_for_server(self, timeout):
        return self.client.wait_for_server(rospy.Duration(timeout))

    def __call__(self, goal):
        from actionlib import CommState
        done = threading.Event()

        def on_transition(gh):
            if gh.get_comm_state() == CommState.DONE:
                done.set()

        gh = self.client.send_goal(goal, transition_cb=on_transition)
        while not done.wait(0.5):
            if rospy.is_shutdown():
                return None
            if gh.get_comm_state() == CommState.DONE:   # the handle itself, in case
                break
        return gh.get_result()


class Arm:
    """A robot as a production controller uses it: pick-and-place and moves, through motion
    control's actions; the gripper's services belong to motion control's pick_place."""

    def __init__(self, name):
        from motion_control.msg import MoveAction, PickPlaceAction
        self.name = name
        self.base = name + "/base_link"
        self.pick_place_call = ActionCall("/%s/pick_place" % name, PickPlaceAction)
        self.move_call = ActionCall("/%s/move" % name, MoveAction)
        if not self.pick_place_call.wait_for_server(120):
            raise RuntimeError("no motion control for %s" % name)
        self.move_call.wait_for_server(30)

    def pick_place(self, pick_xyz, place_xyz, approach=0.12, speed=0.3):
        from motion_control.msg import PickPlaceGoal
        goal = PickPlaceGoal(pick=tool_down(self.base, pick_xyz), place=tool_down(self.base, place_xyz),
                             approach_height=approach, speed=speed)
        for attempt in range(3):
            r = self.pick_place_call(goal)
            if r is not None and r.success:
                return r.workpiece
            why = r.message if r else "no result"
            if "protective stop" not in why:
                break
            # the cell's automatic recovery: the arm stopped because its commands were late
            # (not because of a collision, which motion control would report): reset and go on
            rospy.logwarn("%s: %s; resetting", self.name, why)
            from std_srvs.srv import Trigger
            rospy.ServiceProxy("/%s/reset" % self.name, Trigger)()
            rospy.sleep(0.5)
        raise RuntimeError("%s: pick and place failed: %s" % (self.name, why))

    def home(self, speed=0.5):
        from motion_control.msg import MoveGoal
        self.move_call(MoveGoal(mode="joint", joints=[0, -1.5708, 1.5708, -1.5708, -1.5708, 0], speed=speed))


class Latest:
    """The latest message of a topic, with a wait."""

    def __init__(self, topic, cls):
        self.msg = None
        self._cv = threading.Condition()
        rospy.Subscriber(topic, cls, self._on, queue_size=1)

    def _on(self, m):
        with self._cv:
            self.msg = m
            self._cv.notify_all()

    def wait(self, pred=lambda m: True, timeout=None):
        end = None if timeout is None else rospy.get_time() + timeout
        with self._cv:
            while not rospy.is_shutdown():
                if self.msg is not None and pred(self.msg):
                    return self.msg
                if end is not None and rospy.get_time() > end:
                    return None
                self._cv.wait(0.1)
        return None
