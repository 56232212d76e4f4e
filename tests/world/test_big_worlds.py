"""Big worlds load fast and exactly: a plain list of boxes is built straight from its YAML nodes
(:func:`morphomove.world.safe_yaml.box_list`) into the values the generic constructor builds,
so the schema validates them with the same messages and lines; anything else (aliases, merge
keys, numbers only PyYAML reads) takes the generic constructor."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from morphomove.errors import ScenarioError
from morphomove.world import safe_yaml
from morphomove.world.safe_yaml import LOADERS
from morphomove.world.scenario import load_scenario

HEAD = "world:\n  size_m: [8.0, 4.0, 2.0]\n  resolution_m: 0.1\n  obstacles:\n"
TAIL = "start: [0.5, 0.5, 0.0]\ngoal: [7.5, 0.5, 0.0]\n"


def _boxes(n: int) -> list[str]:
    """``n`` small boxes along y = 3 m, one per line of a block list."""
    return [
        f"    - box: {{min: [{1 + 0.005 * (i % 1000):.3f}, 3.0, 0.0], "
        f"max: [{1.004 + 0.005 * (i % 1000):.3f}, 3.1, 0.5]}}\n"
        for i in range(n)
    ]


def _fast_values(text: str) -> tuple[object, int]:
    """The loader's value of ``text`` and how many lists it built straight from the nodes."""
    loader = safe_yaml.LOADER(text)
    try:
        node = loader.get_single_node()
        built = safe_yaml.check_nodes(node, "test", may_alias=True)
        loader.constructed_objects.update(built)
        return loader.construct_document(node), len(built)
    finally:
        loader.dispose()


PLAIN = [
    "[{box: {min: [1, 2.5, -0.0], max: [2, 3, 4]}}]",
    "[{box: {max: [2.0, 3.0, 4.0], min: [1e-3, +2, 1_0.5]}}]",  # max first, YAML 1.2 float
    "[{box: {min: [.5, 1., 1.0E+1], max: [10, 20, 30]}}]",
    "[{box: {min: [-1.5e2, 0, 0], max: [0.0, 1, 12345678901234567]}}]",
    "[]",
]
NOT_PLAIN = [
    "[{box: {min: [0x1F, 0, 0], max: [40, 1, 1]}}]",  # hexadecimal: PyYAML's own reading
    "[{box: {min: [1:30, 0, 0], max: [100, 1, 1]}}]",  # sexagesimal
    "[{box: {min: [012, 0, 0], max: [40, 1, 1]}}]",  # octal
    "[{box: {min: [0_12, 0, 0], max: [40, 1, 1]}}]",
    "[{box: {min: [0b11, 0, 0], max: [40, 1, 1]}}]",
    "[{box: {min: [.inf, 0, 0], max: [1, 1, 1]}}]",
    "[{box: {min: ['1', 0, 0], max: [1, 1, 1]}}]",  # a string: the schema refuses it
    "[{box: {min: [true, 0, 0], max: [1, 1, 1]}}]",
    "[{box: {min: [1, 0], max: [1, 1, 1]}}]",  # too short
    "[{box: {min: [1, 0, 0], min: [1, 1, 1]}}]",  # a duplicate key
    "[{box: {min: [1, 0, 0], max: [1, 1, 1], colour: red}}]",
    "[{bx: {min: [1, 0, 0], max: [1, 1, 1]}}]",
    "[{box: {<<: {min: [1, 0, 0]}, max: [1, 1, 1]}}]",  # a merge key
    "[{box: &b {min: [1, 0, 0], max: [1, 1, 1]}}, {box: *b}]",  # an alias
    "[{box: {min: [!!str 1, 0, 0], max: [1, 1, 1]}}]",
    "[{box: {min: [" + "9" * 5000 + ", 0, 0], max: [1, 1, 1]}}]",  # too long for int()
    "[1, 2]",
]


@pytest.mark.parametrize("boxes", PLAIN + NOT_PLAIN)
def test_a_box_list_is_built_as_the_generic_constructor_builds_it(boxes):
    text = f"world:\n  obstacles: {boxes}\n"
    try:
        expected = repr(yaml.load(text, Loader=LOADERS["python"]))  # the generic constructor
    except Exception as exc:  # the same failure is wanted, whatever it is
        expected = type(exc).__name__
    try:
        data, fast = _fast_values(text)
        got = repr(data)
    except Exception as exc:
        got, fast = type(exc).__name__, 0
    assert got == expected  # repr: 1 and 1.0, 0.0 and -0.0 are told apart
    assert fast == (1 if boxes in PLAIN else 0)


def test_a_bad_box_deep_in_a_long_list_is_named_with_its_line(tmp_path):
    boxes = _boxes(3000)
    boxes[1234] = "    - box: {min: [2.5, 3.0, 0.0], max: [2.4, 3.1, 0.5]}\n"
    boxes[2345] = "    - box: {min: [1e300, 3.0, 0.0], max: [2.4, 3.1, 0.5]}\n"
    path = tmp_path / "long.yaml"
    path.write_text(HEAD + "".join(boxes) + TAIL, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value).splitlines() == [
        "world.obstacles.1234.box: min x = 2.5 is greater than max x = 2.4 (line 1239)",
        "  world.obstacles.2345.box.min.0: must be between -1e+06 and 1e+06 m (1000 km either "
        "way, far beyond any world a grid holds), got 1e+300 (line 2350)",
    ]
    assert info.value.key == "world.obstacles.1234.box"


def test_aliased_boxes_still_count_against_the_node_limit(monkeypatch, tmp_path):
    monkeypatch.setattr(safe_yaml, "MAX_NODES", 1000)
    first = "    - &b {box: {min: [1.0, 3.0, 0.0], max: [1.1, 3.1, 0.5]}}\n"
    path = tmp_path / "aliased.yaml"
    path.write_text(HEAD + first + "    - *b\n" * 100 + TAIL, encoding="utf-8")
    with pytest.raises(ScenarioError, match="more than the limit of 1,000") as info:
        load_scenario(path)
    assert info.value.key == "world.obstacles"
    path.write_text(HEAD + first + "    - *b\n" * 10 + TAIL, encoding="utf-8")  # 130 nodes
    assert len(load_scenario(path).boxes) == 11


def test_a_start_inside_box_n_of_a_long_list_names_it(tmp_path):
    boxes = _boxes(500)
    boxes[321] = "    - box: {min: [0.4, 0.4, 0.0], max: [0.6, 0.6, 0.5]}\n"
    path = tmp_path / "start.yaml"
    path.write_text(HEAD + "".join(boxes) + TAIL, encoding="utf-8")
    with pytest.raises(ScenarioError, match=r"lies inside obstacle world\.obstacles\.321") as info:
        load_scenario(path)
    assert info.value.key == "start"


@pytest.mark.slow
def test_a_world_of_100000_boxes_loads(tmp_path: Path) -> None:
    path = tmp_path / "huge.yaml"
    path.write_text(HEAD + "".join(_boxes(100_000)) + TAIL, encoding="utf-8")
    sc = load_scenario(path)
    assert len(sc.boxes) == 100_000
    assert sc.boxes[99_999] == ((5.995, 3.0, 0.0), (5.999, 3.1, 0.5))
    assert sc.grid.occupied[10, 30, 0] and not sc.grid.occupied[10, 29, 0]  # box 10 covers it
