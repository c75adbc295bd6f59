"""scripts/print-failures: what a failed test said, from JUnit files as catkin, rostest and
pytest write them, so that a CI log shows why a test failed and not only which."""
import os
import subprocess
import sys

from conftest import ROOT

SCRIPT = os.path.join(ROOT, "scripts", "print-failures")

NODE_XML = """<?xml version="1.0" encoding="utf-8"?>
<testsuite errors="0" failures="1" name="unittest.suite.TestSuite" tests="2" time="40.1">
  <testcase classname="emulator.DemonstratorWithFaults" name="test_ok" time="1.0"/>
  <testcase classname="emulator.DemonstratorWithFaults" name="test_the_order_list_completes" time="39.0">
    <failure message="orders not done: total 6 done 5" type="AssertionError">Traceback (most recent call last):
  File "test_demonstrator_faults_ros.py", line 27, in test_the_order_list_completes
AssertionError: False is not true : orders not done: total 6 done 5</failure>
  </testcase>
</testsuite>
"""

PYTEST_XML = """<?xml version="1.0" encoding="utf-8"?>
<testsuites><testsuite name="pytest" errors="1" failures="0" skipped="0" tests="1">
  <testcase classname="test.system.test_x" name="test_y">
    <error message="fixture broke">OSError: port taken</error></testcase>
</testsuite></testsuites>
"""


def run(*paths, lines=None):
    cmd = [sys.executable, SCRIPT] + (["--lines", str(lines)] if lines else []) + [str(p) for p in paths]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60)


def test_it_prints_each_failure_once_with_its_message(tmp_path):
    d = tmp_path / "test_results" / "emulator"
    d.mkdir(parents=True)
    (d / "rosunit-demonstrator_faults.xml").write_text(NODE_XML)
    (d / "copy-of-the-same.xml").write_text(NODE_XML)  # rostest's wrapper repeats its node's failure
    py = tmp_path / "pytest.xml"
    py.write_text(PYTEST_XML)
    r = run(tmp_path / "test_results", py)
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("test_the_order_list_completes") == 1 + 1  # the heading and the traceback
    assert "orders not done: total 6 done 5" in r.stdout
    assert "error test.system.test_x.test_y" in r.stdout and "OSError: port taken" in r.stdout
    assert "test_ok" not in r.stdout


def test_a_long_message_is_cut_to_its_last_lines_and_a_broken_file_is_named(tmp_path):
    long = NODE_XML.replace("Traceback (most recent call last):",
                            "Traceback (most recent call last):\n" + "\n".join("frame %d" % i for i in range(100)))
    (tmp_path / "long.xml").write_text(long)
    (tmp_path / "broken.xml").write_text("<testsuite><testcase")
    r = run(tmp_path, lines=5)
    assert r.returncode == 0, r.stderr
    assert "frame 50\n" not in r.stdout and "[... " in r.stdout and "frame 99" in r.stdout
    assert "frame 0\n" in r.stdout  # the head of the message stays
    assert "AssertionError: False is not true" in r.stdout
    assert "unreadable broken.xml" in r.stdout
