"""Shared pytest set-up: where the built emulator and the Python package are, and free ports."""
import os
import socket
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEVEL = os.path.join(ROOT, "catkin_ws", "devel")
EMULATOR_BIN = os.path.join(DEVEL, "lib", "emulator", "emulator")
MODELS = os.path.join(ROOT, "models")

sys.path.insert(0, os.path.join(ROOT, "catkin_ws", "src", "emulator", "python"))
sys.path.insert(0, os.path.join(ROOT, "python_devices"))
# the external motion control, from its source folder (a build also puts it on the path)
sys.path.insert(0, os.path.join(ROOT, "catkin_ws", "src", "motion_control", "src"))
sys.path.insert(0, os.path.join(ROOT, "catkin_ws", "src", "agv_navigation", "src"))


def free_ports(n, udp=False):
    """n loopback ports free at the time of asking (TCP, or UDP), all held until all are known.
    Another process may take one before its user binds it: users that bind retry."""
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM if udp else socket.SOCK_STREAM) for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


def free_port(udp=False):
    return free_ports(1, udp)[0]
