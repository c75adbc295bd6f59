"""The Python device API without the emulator: parameter declarations and module discovery."""
import os
import textwrap

import pytest

from emulator import Device, Param, REQUIRED
from emulator import _host


def write_module(tmp_path, name, text):
    d = tmp_path / name
    d.mkdir()
    (d / "__init__.py").write_text(textwrap.dedent(text))
    return str(d / "__init__.py")


def test_param_types_and_defaults():
    assert Param("rate", float, 2.0).type_name == "double"
    assert Param("names", (str,), []).type_name == "list of string"
    assert Param("port", int).default is REQUIRED
    with pytest.raises(TypeError, match="unsupported type"):
        Param("x", dict, {})


def test_discover_reports_types_params_and_failures(tmp_path):
    good = write_module(tmp_path, "good_device", '''
        from emulator import Device, Fault, IoPoint, Param
        class Good(Device):
            """does good things

            more text that --list-devices does not show
            """
            PARAMS = [Param("speed", float, 0.5, "m/s", min=0, max=5), Param("port", int, doc="required"),
                      Param("mode", str, "a", "how", choices=["a", "b"])]
            PRIORITY = 3
            FAULTS = [Fault("stuck", "keeps its value"),
                      Fault("slow", "runs slow", [Param("by", float, 0.5, "x", max=1)])]
            IO_POINTS = [IoPoint("run", "bool", "in", "1: run"), IoPoint("rpm", "float", "out", "1/min", max=3000)]
            def configure(self, ctx):
                pass
    ''')
    broken = write_module(tmp_path, "broken_device", '''
        from emulator import Device
        import a_module_that_does_not_exist
    ''')
    empty = write_module(tmp_path, "empty_device", "X = 1\n")
    found, failures = _host.discover([str(tmp_path)])
    assert found == [("good_device", "does good things",
                      [("speed", "double", "0.5", "m/s", 0.0, 5.0, False, []),
                       ("port", "int", "", "required", -1e9, 1e9, False, []),
                       ("mode", "string", "a", "how", -1e9, 1e9, False, ["a", "b"])], 3, good,
                      [("stuck", "keeps its value", []),
                       ("slow", "runs slow", [("by", "double", "0.5", "x", -1e9, 1.0, False, [])])],
                      [("run", "bool", "in", "1: run", -1e9, 1e9), ("rpm", "float", "out", "1/min", -1e9, 3000.0)])]
    failures = dict(failures)
    assert failures[broken].endswith("ModuleNotFoundError: No module named 'a_module_that_does_not_exist'")
    assert failures[broken].startswith(broken + ":3: ")
    assert failures[empty] == "defines no subclass of emulator.Device"
    # a second discovery does not import again, and reports the same
    again, _ = _host.discover([str(tmp_path)])
    assert again == found


def test_repository_devices_are_discoverable():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
    found, failures = _host.discover([os.path.join(root, "python_devices")])
    assert failures == []
    names = [f[0] for f in found]
    assert "entity_spawner" in names
    for name, doc, params, _prio, _origin, faults, io_points in found:
        assert doc, "%s has no one-line doc" % name
        for pname, _type, _default, pdoc, *_range in params:
            assert pdoc, "%s.%s has no doc" % (name, pname)
        for fname, fdoc, _params in faults:
            assert fdoc, "%s's fault %s has no doc" % (name, fname)
        for point in io_points:
            assert point[3], "%s's IO point %s has no doc" % (name, point[0])
    faults = {f[0]: [x[0] for x in f[5]] for f in found}
    assert faults["cnc_machine"] == ["breakdown"]
    assert faults["vision_system"] == ["stuck_on", "stuck_off", "dropout"]
    io = {f[0]: [(x[0], x[1], x[2]) for x in f[6]] for f in found}
    assert io["cnc_machine"] == [("busy", "bool", "out"), ("done", "bool", "out")]


def test_io_points_are_declared_with_a_known_type_and_direction():
    from emulator import IoPoint
    with pytest.raises(TypeError, match="type must be one of"):
        IoPoint("x", "double", "in")
    with pytest.raises(TypeError, match="direction must be one of"):
        IoPoint("x", "bool", "input")


def test_a_faults_parameter_needs_a_default():
    from emulator import Fault
    with pytest.raises(TypeError, match="needs a default"):
        Fault("slow", "runs slow", [Param("by", float)])


def test_base_device_must_configure():
    with pytest.raises(NotImplementedError):
        Device().configure(None)
