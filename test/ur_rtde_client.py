"""ur_rtde, the RTDE client library robot programs use, from the venv scripts/setup-test-venv
makes (PyPI; Debian has no package). The same CPython 3.11 runs the tests, so they import it
from that venv's site-packages. Missing, `MISSING` says why and the modules are None: a test
that needs it fails on that (never a skip: the suite must not pass without its client)."""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.environ.get("EMULATOR_TEST_VENV", os.path.join(ROOT, "catkin_ws", "build", "test_venv"))
SITE = os.path.join(VENV, "lib", "python%d.%d" % sys.version_info[:2], "site-packages")
if os.path.isdir(SITE) and SITE not in sys.path:
    sys.path.append(SITE)
MISSING = ""
try:
    import rtde_io  # noqa: F401
    import rtde_receive  # noqa: F401
except ImportError as e:
    rtde_receive = rtde_io = None
    MISSING = "ur_rtde is not in %s (%s): run scripts/setup-test-venv" % (SITE, e)
