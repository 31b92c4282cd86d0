"""Unknown private parameters: found and the nearest valid name suggested (no roscore)."""
import dataclasses

from autocharge.ros.params import unknown_names


@dataclasses.dataclass
class A:
    tag_timeout: float = 1.0
    distance_min: float = 0.25


@dataclasses.dataclass
class B:
    marker_id: int = 0


def test_misspelt_keys_are_found_with_the_nearest_valid_name():
    given = ["tag_timout", "distance_min", "marker_id", "colour", "smooth/k_phi"]
    assert unknown_names(given, (A, B)) == [("colour", None), ("smooth", None),
                                            ("tag_timout", "tag_timeout")]


def test_every_key_of_some_class_is_known():
    assert unknown_names(["tag_timeout", "marker_id"], (A, B)) == []
