"""What tests and benchmarks share for the processes they start: free loopback ports, and
stopping a process group (a roslaunch, an emulator with its master) for good."""
import os
import signal
import socket
import subprocess
import time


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


def stop_group(proc, sig=signal.SIGINT, timeout=20):
    """Ends the process group `proc` leads (started with start_new_session=True): `sig`, then
    SIGKILL if it is not gone within `timeout` s. A plant left running would hold its ports."""
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, sig)
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    except ProcessLookupError:
        proc.wait()


def start_master(port, env):
    """A rosmaster on loopback `port` (its own process group), once it accepts connections."""
    m = subprocess.Popen(["rosmaster", "--core", "-p", str(port), "-w", "3"], env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 20
    while time.time() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
            return m
        except OSError:
            time.sleep(0.1)
    m.kill()
    raise RuntimeError("rosmaster did not start on port %d" % port)
