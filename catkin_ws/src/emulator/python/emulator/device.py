"""The Device base class and parameter declarations for Python devices."""


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED = _Required()

# Python spellings of the core's parameter types.
_TYPE_NAMES = {
    bool: "bool",
    int: "int",
    float: "double",
    str: "string",
    "vec3": "vec3",
    (float,): "list of double",
    (str,): "list of string",
    "yaml": "yaml",
}


# Every number without a declared range must lie within this one (as in the core).
DEFAULT_BOUND = 1e9


class Param:
    """One declared parameter: name, type, default (or REQUIRED), one line of doc, and what a
    value may be: ``min``/``max`` for every number of it, ``positive`` (> 0), ``choices`` for a
    string (or each string of a list).

    Types: bool, int, float, str, "vec3", (float,) for a list of numbers, (str,) for a list of
    strings, "yaml" for any structure. The scene loader rejects unknown keys, wrong types and
    values out of range before the device sees them; ``ctx.check(name, value)`` applies the same
    range to a runtime request.
    """

    def __init__(self, name, type, default=REQUIRED, doc="", min=None, max=None, positive=False, choices=None):
        if type not in _TYPE_NAMES:
            raise TypeError("Param %r: unsupported type %r" % (name, type))
        self.name = name
        self.type = type
        self.default = default
        self.doc = doc
        self.positive = bool(positive)
        self.min = float(0 if positive and min is None else (-DEFAULT_BOUND if min is None else min))
        self.max = float(DEFAULT_BOUND if max is None else max)
        self.choices = [str(c) for c in (choices or [])]

    @property
    def type_name(self):
        return _TYPE_NAMES[self.type]


class Fault:
    """One fault a device type can suffer: name, one line of doc, and the parameters an injection
    may give (Param, each with a default). Declared in the class's FAULTS; the emulator keeps the
    schedule, the events and the diagnostics, and calls ``set_fault(name, active, params)``."""

    def __init__(self, name, doc="", params=()):
        self.name = name
        self.doc = doc
        self.params = list(params)
        for p in self.params:
            if p.default is REQUIRED:
                raise TypeError("Fault %r: parameter %r needs a default" % (name, p.name))


class IoPoint:
    """One IO point of a device type, as a PLC sees it: name, type (bool, int or float),
    direction ("in": written by the PLC, "out": read by it, "in/out": both), one line of doc (with
    the unit), and for int and float the range a write may have. Declared in the class's
    IO_POINTS; the emulator calls ``read_io(name)`` (every point) and ``write_io(name, value)``
    (the writable ones, already checked against this declaration) on the sim thread."""

    TYPES = ("bool", "int", "float")
    DIRECTIONS = ("in", "out", "in/out")

    def __init__(self, name, type, direction, doc="", min=None, max=None):
        if type not in self.TYPES:
            raise TypeError("IoPoint %r: type must be one of %s, not %r" % (name, self.TYPES, type))
        if direction not in self.DIRECTIONS:
            raise TypeError("IoPoint %r: direction must be one of %s, not %r" % (name, self.DIRECTIONS, direction))
        self.name, self.type, self.direction, self.doc = name, type, direction, doc
        self.min = float(-DEFAULT_BOUND if min is None else min)
        self.max = float(DEFAULT_BOUND if max is None else max)


class BadRequest(ValueError):
    """Raise from a service handler to reject a request; the device keeps running."""


class Device:
    """Base class of Python devices.

    Class attributes:
      TYPE      the scene's ``type:`` (default: the module folder's name)
      PARAMS    list of Param
      PRIORITY  lower runs first within each phase of the frame (default 0)
      FAULTS    list of Fault: what it can suffer (injected by name)
      IO_POINTS list of IoPoint: its signals as a PLC sees them; then it defines
                ``read_io(point)`` and, for writable points, ``write_io(point, value)`` (returns
                None when taken, or a string: why not)
    The first line of the class docstring is the one-line doc of ``--list-devices``.
    """

    TYPE = None
    PARAMS = []
    PRIORITY = 0
    FAULTS = []
    IO_POINTS = []

    def configure(self, ctx):
        raise NotImplementedError("a device must implement configure(ctx)")
