"""ROS interfaces for Python devices, with every callback delivered on the simulation thread.

rospy runs its callbacks on its own threads. Here they only queue the work; the emulator
drains the queue at the start of each frame (and while paused), so device code never needs a
lock and a run with the same inputs is repeatable.
"""
import collections
import threading
import traceback

import rospy

from .device import BadRequest

_queue = collections.deque()

try:
    from _emulator_core import note_queued as _note_queued
except ImportError:  # outside the emulator (a device's unit test): whoever drains, drains always
    def _note_queued():
        pass


def _enqueue(call):
    _queue.append(call)
    _note_queued()  # after the append: the sim thread looks at the queue once it sees the note


_SERVICE_WAIT_S = 60.0


class _Call:
    __slots__ = ("fn", "args", "done", "result", "error", "owner")

    def __init__(self, owner, fn, args, wait):
        self.owner = owner
        self.fn = fn
        self.args = args
        self.done = threading.Event() if wait else None
        self.result = None
        self.error = None


def deliver(on_fault):
    """Run every queued callback on this (the simulation) thread."""
    while _queue:
        call = _queue.popleft()
        if call.owner.faulted:
            call.error = "device '%s' is faulted" % call.owner.name
        else:
            try:
                call.result = call.fn(*call.args)
            except BadRequest as e:
                call.error = str(e)
                call.owner.ctx.event("bad_request", error=str(e))
            except Exception as e:  # a bug in the device: fault it, the plant runs on
                call.error = "%s: %s" % (type(e).__name__, e)
                on_fault(call.owner, traceback.format_exc())
        if call.done is not None:
            call.done.set()


class DeviceRos:
    """What a Python device gets as ``ctx.ros``: names are relative to ``/<device>/``."""

    def __init__(self, owner):
        self._owner = owner
        self._ns = "/" + owner.name + "/"
        self._handles = []

    def resolve(self, name):
        return name if name.startswith("/") else self._ns + name

    def publisher(self, topic, msg_class, latch=False, queue_size=10):
        pub = rospy.Publisher(self.resolve(topic), msg_class, latch=latch, queue_size=queue_size)
        self._handles.append(pub)
        return pub

    def subscriber(self, topic, msg_class, callback, queue_size=100):
        owner = self._owner

        def enqueue(msg):
            _enqueue(_Call(owner, callback, (msg,), wait=False))

        sub = rospy.Subscriber(self.resolve(topic), msg_class, enqueue, queue_size=queue_size)
        self._handles.append(sub)
        return sub

    def service(self, name, srv_class, handler):
        owner = self._owner

        def serve(req):
            call = _Call(owner, handler, (req,), wait=True)
            _enqueue(call)
            if not call.done.wait(_SERVICE_WAIT_S):
                raise rospy.ServiceException("the emulator did not serve the call within %.0f s" % _SERVICE_WAIT_S)
            if call.error is not None:
                raise rospy.ServiceException(call.error)
            return call.result

        srv = rospy.Service(self.resolve(name), srv_class, serve)
        self._handles.append(srv)
        return srv

    def close(self):
        for h in self._handles:
            for m in ("unregister", "shutdown"):
                if hasattr(h, m):
                    try:
                        getattr(h, m)()
                    except Exception:
                        pass
                    break
        self._handles = []


def init(node_name):
    # No signal handlers: the emulator owns SIGINT/SIGTERM and shuts rospy down itself.
    rospy.init_node(node_name, argv=[node_name], anonymous=False, disable_signals=True)


def shutdown():
    rospy.signal_shutdown("emulator stopping")
