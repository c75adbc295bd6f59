"""Shared pytest set-up: where the built emulator and the Python package are, and free ports."""
import os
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
# its compiled kinematics core, which only a build makes
sys.path.append(os.path.join(DEVEL, "lib", "python3", "dist-packages"))


from procs import free_port, free_ports, start_master, stop_group  # noqa: E402,F401 (shared with the benchmarks)
