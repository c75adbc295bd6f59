"""entity_spawner's shape entries, without the emulator (the ranges of its requests are the
emulator's, tested through ROS in test/rostest/test_core_ros.py)."""
import pytest

from emulator import BadRequest
from entity_spawner import _shape_entry


def accept(param, value, what):
    return value


def test_shape_entries_are_scene_entries():
    assert _shape_entry(accept, "box", [1, 2, 3]) == {"box": [1.0, 2.0, 3.0]}
    assert _shape_entry(accept, "sphere", [0.5]) == {"sphere": 0.5}
    assert _shape_entry(accept, "capsule", [0.1, 0.4]) == {"capsule": {"radius": 0.1, "length": 0.4}}


@pytest.mark.parametrize("shape,size,message", [
    ("box", [1, 2], "a box needs 3 size values, got 2"),
    ("sphere", [], "a sphere needs 1 size values, got 0"),
])
def test_a_wrong_size_count_is_a_bad_request(shape, size, message):
    with pytest.raises(BadRequest, match=message):
        _shape_entry(accept, shape, size)


def test_every_value_is_checked():
    seen = []
    _shape_entry(lambda p, v, w: seen.append((p, v)), "cylinder", [0.1, 0.4])
    assert seen == [("shape", "cylinder"), ("size", 0.1), ("size", 0.4)]
