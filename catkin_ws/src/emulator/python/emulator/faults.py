"""Faults that Python device types share (the C++ sensors have the same in sensor_faults.hpp)."""
from .device import Fault

SENSOR_FAULTS = [
    Fault("stuck_on", "reports presence, whatever is there"),
    Fault("stuck_off", "reports nothing there, whatever is"),
    Fault("dropout", "says nothing: no messages, no events (it speaks again when the fault ends)"),
]


class SensorFaults:
    """Which of SENSOR_FAULTS a sensor suffers now: ``set(name, active)`` from set_fault (True
    if the name is one of them), ``reading(real)`` what it reports, ``silent`` in a dropout."""

    def __init__(self):
        self.active = set()

    def set(self, fault, active):
        if fault not in ("stuck_on", "stuck_off", "dropout"):
            return False
        (self.active.add if active else self.active.discard)(fault)
        return True

    def reading(self, real):
        return True if "stuck_on" in self.active else False if "stuck_off" in self.active else real

    @property
    def silent(self):
        return "dropout" in self.active
