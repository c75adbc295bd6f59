"""Python side of the factory emulator's device API.

A Python device is a class deriving from :class:`Device` in a module folder under
``python_devices/`` (or a folder given with ``--python-path`` or the scene's ``python_paths``).
It runs inside the emulator, on the simulation thread, with the same contract as a native
device: ``configure(ctx)``, and optionally ``pre_step(info)``, ``post_step(info)``,
``on_contact(event)``, ``reset()``, ``shutdown()`` and ``diagnostics()``.
"""
from .device import BadRequest, Device, Fault, IoPoint, Param, REQUIRED

__all__ = ["BadRequest", "Device", "Fault", "IoPoint", "Param", "REQUIRED"]
