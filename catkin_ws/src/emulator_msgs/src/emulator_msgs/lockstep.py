"""The client side of the emulator's free-mode lockstep (emulator_msgs/LockstepAck on /lockstep).

A controller paced by sim time calls `cycle_done()` at the end of each cycle (its commands sent):
in free mode the emulator then starts no frame at or after the controller's next cycle (now +
period, or `next_cycle`) until the next call, so the controller never falls behind a world that
runs as fast as it can.
`leave()` when it stops cycling (a path follower between trips). With /use_sim_time false (a
real plant) it publishes nothing: the controller runs unchanged.
"""
import rospy

from emulator_msgs.msg import LockstepAck


class LockstepClient:
    def __init__(self, client, period):
        self.client = client
        self.period = float(period)
        self.active = False
        self.pub = None
        if rospy.get_param("/use_sim_time", False):
            self.pub = rospy.Publisher("/lockstep", LockstepAck, queue_size=20, tcp_nodelay=True)

    def cycle_done(self, next_cycle=None):
        if self.pub is None:
            return
        self.active = True
        now = rospy.get_rostime()
        period = self.period if next_cycle is None else max(next_cycle - now.to_sec(), 1e-4)
        self.pub.publish(LockstepAck(client=self.client, done=now, period=period))

    def leave(self):
        if self.pub is None or not self.active:
            return
        self.active = False
        self.pub.publish(LockstepAck(client=self.client, leaving=True))
