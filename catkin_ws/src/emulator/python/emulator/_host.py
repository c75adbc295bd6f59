"""What the C++ emulator calls in the embedded interpreter: find device types, create devices,
deliver ROS callbacks. Not for device authors."""
import importlib.util
import inspect
import json
import os
import random
import sys
import traceback

import yaml

from .device import REQUIRED, BadRequest, Device

_types = {}          # type name -> class
_loaded = {}         # module __init__.py -> the type records it gave (imported once per process)
_ros_ready = False
_devices = []


def _default_yaml(p):
    if p.default is REQUIRED:
        return ""
    return yaml.safe_dump(p.default, default_flow_style=True).strip().removesuffix("...").strip()


def _doc_line(cls):
    doc = inspect.getdoc(cls) or ""
    return doc.strip().splitlines()[0] if doc.strip() else ""


def _param_records(params):
    return [(p.name, p.type_name, _default_yaml(p), p.doc, p.min, p.max, p.positive, p.choices) for p in params]


def discover(dirs):
    """Import every device module folder under `dirs`.

    Returns (types, failures): types as (name, doc, params, priority, origin, faults), params as
    (name, type_name, default_yaml, doc, min, max, positive, choices), faults as (name, doc,
    params); failures as (origin, message). A module that fails
    to import fails alone.
    """
    found, failures, seen = [], [], set()
    for d in dirs:
        if not os.path.isdir(d):
            continue
        for entry in sorted(os.listdir(d)):
            init = os.path.join(d, entry, "__init__.py")
            if not os.path.isfile(init) or entry in seen:
                continue
            seen.add(entry)
            if init in _loaded:
                found.extend(_loaded[init])
                continue
            modname = "emulator_devices." + entry
            try:
                spec = importlib.util.spec_from_file_location(modname, init,
                                                              submodule_search_locations=[os.path.join(d, entry)])
                mod = importlib.util.module_from_spec(spec)
                sys.modules[modname] = mod
                spec.loader.exec_module(mod)
            except Exception as e:
                sys.modules.pop(modname, None)
                tb = traceback.extract_tb(e.__traceback__)
                where = ""
                if isinstance(e, SyntaxError):
                    where = "%s:%s: " % (e.filename, e.lineno)
                elif tb:
                    where = "%s:%s: " % (tb[-1].filename, tb[-1].lineno)
                msg = where + "".join(traceback.format_exception_only(type(e), e)).strip().splitlines()[-1]
                failures.append((init, msg))
                continue
            classes = [c for c in vars(mod).values()
                       if inspect.isclass(c) and issubclass(c, Device) and c is not Device
                       and c.__module__.startswith(modname)]
            if not classes:
                failures.append((init, "defines no subclass of emulator.Device"))
            records = []
            for cls in classes:
                name = cls.TYPE or entry
                if name in _types:
                    failures.append((init, "device type '%s' is defined twice" % name))
                    continue
                _types[name] = cls
                records.append((name, _doc_line(cls), _param_records(cls.PARAMS), int(cls.PRIORITY), init,
                                [(f.name, f.doc, _param_records(f.params)) for f in cls.FAULTS],
                                [(p.name, p.type, p.direction, p.doc, p.min, p.max) for p in cls.IO_POINTS]))
            _loaded[init] = records
            found.extend(records)
    return found, failures


class Context:
    """What a Python device sees: ``ctx.name``, ``ctx.params``, ``ctx.pose``, ``ctx.world``,
    ``ctx.workpieces``,
    ``ctx.event(...)``, ``ctx.rng``, ``ctx.listen_contacts(entity)`` and ``ctx.ros`` (None when
    the emulator runs without ROS)."""

    def __init__(self, handle, params):
        self._h = handle
        self.name = handle.name
        self.params = params
        self.pose = handle.pose          # ((x, y, z), (qx, qy, qz, qw)) in the world
        self.parent = handle.parent
        self.where = handle.where
        self.world = handle.world
        self.workpieces = handle.workpieces
        self.rng = random.Random(handle.seed)
        self.ros = None
        self.faulted = False

    def event(self, what, **fields):
        self._h.event(what, json.dumps(fields, separators=(",", ":"), allow_nan=False, default=str))

    def listen_contacts(self, entity):
        self._h.listen_contacts(entity)

    def check(self, param, value, what=None):
        """Refuse a request's `value` (BadRequest) unless it lies in the range declared for
        parameter `param`, exactly as the scene's value of it was checked. Returns the value."""
        why = self._h.check_param(param, value)
        if why:
            raise BadRequest("%s: %s" % (what, why.split(": ", 1)[1]) if what else why)
        return value


class _Slot:
    """A created device with its context; `faulted` stops its queued callbacks."""

    def __init__(self, obj, ctx):
        self.obj = obj
        self.ctx = ctx
        self.name = ctx.name
        self.faulted = False


def create(type_name, handle, params, want_ros):
    cls = _types[type_name]
    obj = cls()
    ctx = Context(handle, params)
    slot = _Slot(obj, ctx)
    if want_ros:
        from . import ros
        ctx.ros = ros.DeviceRos(slot)
    _devices.append(slot)
    hooks = [h for h in ("pre_step", "post_step", "on_contact", "reset", "shutdown", "diagnostics")
             if callable(getattr(obj, h, None))]
    return slot, hooks


def configure(slot):
    slot.obj.configure(slot.ctx)


def reset(slot):
    """The emulator's reset (or the device's own): a fresh random generator, no fault, reset()."""
    slot.ctx.rng = random.Random(slot.ctx._h.seed)
    slot.faulted = False
    slot.ctx.faulted = False
    if callable(getattr(slot.obj, "reset", None)):
        slot.obj.reset()


def set_fault(slot, fault, active, params):
    if not callable(getattr(slot.obj, "set_fault", None)):
        raise NotImplementedError("%s declares fault %r but has no set_fault(name, active, params)"
                                  % (type(slot.obj).__name__, fault))
    slot.obj.set_fault(fault, active, params)


def read_io(slot, point):
    if not callable(getattr(slot.obj, "read_io", None)):
        raise NotImplementedError("%s declares IO point %r but has no read_io(point)"
                                  % (type(slot.obj).__name__, point))
    return float(slot.obj.read_io(point))


def write_io(slot, point, value):
    """"" when the device took it, else why not."""
    if not callable(getattr(slot.obj, "write_io", None)):
        return "%s: not writable (the device has no write_io)" % point
    kind = next((p.type for p in type(slot.obj).IO_POINTS if p.name == point), "float")
    why = slot.obj.write_io(point, {"bool": bool, "int": int}.get(kind, float)(value))
    return "" if why is None else str(why)


def mark_faulted(slot, message):
    slot.faulted = True
    slot.ctx.faulted = True


def _on_fault_from_callback(slot, tb):
    sys.stderr.write("[emulator] device '%s' faulted in a ROS callback:\n%s" % (slot.name, tb))
    slot.faulted = True
    slot.ctx.faulted = True
    _faults.append((slot.name, tb.strip().splitlines()[-1]))


_faults = []


def take_faults():
    out = list(_faults)
    _faults.clear()
    return out


def init_ros(node_name):
    global _ros_ready
    if not _ros_ready:
        from . import ros
        ros.init(node_name)
        _ros_ready = True


def deliver():
    if _ros_ready:
        from . import ros
        ros.deliver(_on_fault_from_callback)


def shutdown():
    for slot in _devices:
        if slot.ctx.ros is not None:
            slot.ctx.ros.close()
    if _ros_ready:
        from . import ros
        ros.shutdown()


def format_exception():
    return traceback.format_exc()
