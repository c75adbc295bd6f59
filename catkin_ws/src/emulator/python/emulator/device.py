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


class Param:
    """One declared parameter: name, type, default (or REQUIRED) and one line of doc.

    Types: bool, int, float, str, "vec3", (float,) for a list of numbers, (str,) for a list of
    strings, "yaml" for any structure. The scene loader rejects unknown keys and wrong types
    before the device sees them.
    """

    def __init__(self, name, type, default=REQUIRED, doc=""):
        if type not in _TYPE_NAMES:
            raise TypeError("Param %r: unsupported type %r" % (name, type))
        self.name = name
        self.type = type
        self.default = default
        self.doc = doc

    @property
    def type_name(self):
        return _TYPE_NAMES[self.type]


class BadRequest(ValueError):
    """Raise from a service handler to reject a request; the device keeps running."""


class Device:
    """Base class of Python devices.

    Class attributes:
      TYPE      the scene's ``type:`` (default: the module folder's name)
      PARAMS    list of Param
      PRIORITY  lower runs first within each phase of the frame (default 0)
    The first line of the class docstring is the one-line doc of ``--list-devices``.
    """

    TYPE = None
    PARAMS = []
    PRIORITY = 0

    def configure(self, ctx):
        raise NotImplementedError("a device must implement configure(ctx)")
