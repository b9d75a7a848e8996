"""``vigil check-scene`` and ``vigil.scene``: shipped scenes load, malformed ones are rejected
with exactly the messages listed in their ``# expect:`` lines."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from vigil import scene

REPO = Path(__file__).resolve().parent.parent
BAD = sorted((REPO / "tests/data/bad_scenes").glob("*.toml"))
GOOD = sorted((REPO / "datasets/scenes").glob("*.toml"))


def expected_lines(path: Path) -> list[str]:
    rel = path.relative_to(REPO)
    return [
        f"{rel}:{line.removeprefix('# expect: ')}"
        for line in path.read_text().splitlines()
        if line.startswith("# expect: ")
    ]


def test_there_are_at_least_twelve_bad_scenes():
    assert len(BAD) >= 12


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_check_scene_prints_the_expected_errors_and_exits_2(vigil, path):
    out = vigil("check-scene", str(path.relative_to(REPO)))
    assert out.returncode == 2
    assert out.stdout == ""
    assert out.stderr.splitlines() == expected_lines(path)


@pytest.mark.parametrize("path", GOOD, ids=lambda p: p.stem)
def test_shipped_scenes_are_ok(vigil, path):
    out = vigil("check-scene", str(path.relative_to(REPO)))
    assert (out.returncode, out.stdout, out.stderr) == (0, "ok\n", "")


def test_load_returns_si_units(repo):
    s = scene.load(repo / "datasets/scenes/free_space.toml")
    assert s["robot"]["fov"] == pytest.approx([-math.radians(30), math.radians(30)])
    assert s["query"]["goal"][2] == pytest.approx(math.radians(-140))
    assert s["landmarks"][0]["kind"] == {
        "kind": "apriltag",
        "family": "tag36h11",
        "ids": [0, 1, 2, 3],
        "size": 0.5,
    }
    # a tag column: the board's side (tag image and two white cells: 14 cells of 8 across the
    # tag), half of it; each face's incidence limit 60 degrees by default
    assert s["landmarks"][0]["column"] == pytest.approx(0.5 * 0.5 * 14 / 8)
    assert s["landmarks"][0]["max_incidence"] == pytest.approx(math.radians(60))


def test_load_raises_with_every_problem(repo):
    path = repo / "tests/data/bad_scenes/fov_axis_outside.toml"
    with pytest.raises(ValueError) as err:
        scene.load(path)
    assert str(err.value).count("\n") == 2
    assert "robot.fov_deg: the optical axis must lie inside the field of view" in str(err.value)


def test_a_missing_file_is_named(vigil):
    out = vigil("check-scene", "no/such/scene.toml")
    assert out.returncode == 2
    assert out.stderr.startswith("no/such/scene.toml: cannot read scene file:")


def test_the_scene_format_doc_lists_every_bad_scene_message(repo):
    doc = (repo / "docs/scene-format.md").read_text()
    for path in BAD:
        for line in expected_lines(path):
            cell = line.removeprefix("tests/data/bad_scenes/").replace("|", "\\|")
            assert f"`{cell}`" in doc, f"docs/scene-format.md is missing: {cell}"
