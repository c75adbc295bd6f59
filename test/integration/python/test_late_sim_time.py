"""A lockstep client that started before /use_sim_time was set (roslaunch starts the emulator,
which sets it, beside the controllers, and on a busy machine a controller may initialize first).
rospy reads the parameter once, at init_node, and would keep the wall clock for good: the
client's acks, stamped with it, held no frame back, and in the demonstrator's fault run the
robots' watchdogs tripped again and again. The client switches such a node to /clock and says
so. A real master, real rospy nodes, a real /clock."""
import os
import subprocess
import sys

from conftest import free_port, start_master, stop_group

NODE = r"""
import sys, time
import rospy
from emulator_msgs.lockstep import LockstepClient
rospy.init_node("late_client")                     # /use_sim_time is not set yet
print("started wallclock=%s" % rospy.rostime.is_wallclock(), flush=True)
deadline = time.time() + 20
while not rospy.get_param("/use_sim_time", False) and time.time() < deadline:
    time.sleep(0.05)
LockstepClient(rospy.get_name(), 0.01)
while rospy.get_time() < 1.0 and time.time() < deadline:
    time.sleep(0.05)
print("time=%.3f wallclock=%s" % (rospy.get_time(), rospy.rostime.is_wallclock()), flush=True)
"""


def test_a_client_that_started_before_use_sim_time_takes_the_clock(tmp_path):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_IP="127.0.0.1",
               ROS_HOSTNAME="127.0.0.1", ROS_HOME=str(tmp_path))
    master = start_master(port, env)
    clock = node = None
    try:
        node = subprocess.Popen([sys.executable, "-c", NODE], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, start_new_session=True)
        assert node.stdout.readline().strip() == "started wallclock=True"
        subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=env, check=True, timeout=30)
        clock = subprocess.Popen(["rostopic", "pub", "-r", "20", "/clock", "rosgraph_msgs/Clock",
                                  "{clock: {secs: 42}}"], env=env, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL, start_new_session=True)
        out, err = node.communicate(timeout=60)
        assert out.strip() == "time=42.000 wallclock=False", (out, err)
        assert "/use_sim_time was set after this node started" in err, err
    finally:
        for proc in (node, clock):
            if proc is not None:
                stop_group(proc)
        stop_group(master)
