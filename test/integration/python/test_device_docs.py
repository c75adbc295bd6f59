"""Docs that cannot drift: every device README's parameter table (between its `<!-- device: T -->`
markers) is what the binary declares (`emulator --list-devices --markdown`: names, types,
defaults, ranges, choices, docs), and every device type has one. `scripts/update-device-docs`
rewrites them."""
import os
import re
import subprocess

from conftest import ROOT


def test_readme_tables_say_what_the_binary_declares():
    r = subprocess.run(["/usr/bin/python3", os.path.join(ROOT, "scripts", "update-device-docs"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, "run scripts/update-device-docs:\n" + r.stdout + r.stderr


def test_the_markdown_list_has_every_type_and_its_ranges():
    out = subprocess.run([os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "emulator"), "--list-devices",
                          "--markdown"], capture_output=True, text=True, check=True).stdout
    assert out.count("<!-- device: ") == out.count("<!-- end device -->") >= 17
    # a declared range and a device reference show as the validation holds them
    assert "| `speed` | double | `0.2` | in [0, 10] | chain speed (m/s) |" in out
    assert "names a pnf_chain" in out


def test_the_protocols_doc_lists_every_declared_io_point():
    out = subprocess.run([os.path.join(ROOT, "catkin_ws", "devel", "lib", "emulator", "emulator"), "--list-devices"],
                         capture_output=True, text=True, check=True).stdout
    doc = open(os.path.join(ROOT, "docs", "industrial_protocols.md")).read()
    declared, kind = [], None
    for line in out.splitlines():
        m = re.match(r"^(\S+)  -  ", line)
        if m:
            kind = m.group(1)
        m = re.match(r"^  io (\S+)\s+(\S+)\s+(\S+)", line)
        if m:
            declared.append((kind, m.group(1), m.group(2), m.group(3)))
    assert len(declared) >= 18
    missing = [d for d in declared if "| `%s` | `%s` | %s | %s |" % d not in doc]
    assert not missing, "docs/industrial_protocols.md lacks the IO points %s" % missing
