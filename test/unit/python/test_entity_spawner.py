"""entity_spawner's request checks, without the emulator."""
import pytest

from emulator import BadRequest
from entity_spawner import _shape_entry


def test_shape_entries_are_scene_entries():
    assert _shape_entry("box", [1, 2, 3]) == {"box": [1.0, 2.0, 3.0]}
    assert _shape_entry("sphere", [0.5]) == {"sphere": 0.5}
    assert _shape_entry("capsule", [0.1, 0.4]) == {"capsule": {"radius": 0.1, "length": 0.4}}


@pytest.mark.parametrize("shape,size,message", [
    ("cone", [1], "shape must be one of box, capsule, cylinder, sphere, not 'cone'"),
    ("box", [1, 2], "a box needs 3 size values, got 2"),
    ("sphere", [float("nan")], "size values must be positive and finite"),
    ("cylinder", [0.1, -1], "size values must be positive and finite"),
])
def test_bad_shapes_are_bad_requests(shape, size, message):
    with pytest.raises(BadRequest, match=message.replace("(", r"\(").replace(")", r"\)")):
        _shape_entry(shape, size)
