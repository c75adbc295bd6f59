"""Robot motion control outside the emulator: kinematics, interpolation, the UDP robot link, the joint data
controller."""
# The compiled kinematics core is built into the devel (or install) space's motion_control
# folder; imported from this source folder, the package spans that one too.
from pkgutil import extend_path

__path__ = extend_path(__path__, __name__)
