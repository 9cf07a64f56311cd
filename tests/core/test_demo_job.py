"""The main job on the bundled room (core.demo): plan, checks and picture, and its errors."""
import json

import pytest

from core import demo
from core.errors import InputError
from core.jobs import directions as directions_mod


def test_demo_plans_the_bundled_directions(tmp_path):
    assert demo.main(["--out", str(tmp_path)]) == 0
    plan = json.loads((tmp_path / "plan.json").read_text())
    kinds = [s["kind"] for s in plan["steps"]]
    assert kinds == ["walk", "sit", "stand_up", "walk", "lie"]
    legs = [leg for s in plan["steps"] if s["kind"] == "walk" for leg in s["legs"]]
    assert len(legs) == 3 and all(leg["length_m"] > 0.5 for leg in legs)
    # every leg ends at its goal: the bundled goals are all on the walkable floor
    for leg in legs:
        assert abs(leg["waypoints"][-1][0] - leg["goal"][0]) < 1e-6
    sit = plan["steps"][1]
    assert sit["surface"] == "seat" and 0.35 < sit["surface_height_m"] < 0.55
    assert plan["steps"][4]["surface"] == "mattress"
    png = (tmp_path / "topdown.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000


def test_lying_on_a_chair_is_refused_with_the_object_named(tmp_path):
    source = directions_mod.load(demo.DEFAULT_DIRECTIONS)
    source.steps = [directions_mod.Step(kind="lie", object="Chair.001")]
    source.scene = str(demo.DEFAULT_DIRECTIONS.parent / source.scene)
    path = source.save(tmp_path / "lie_on_chair.json")
    with pytest.raises(InputError, match=r"'Chair.001' \(chair\) has no surface to lie on"):
        demo.plan_directions(directions_mod.load(path), path, lambda text: None)
    assert demo.main(["--directions", str(path), "--out", str(tmp_path / "out")]) == 1


def test_goal_inside_furniture_fails_the_demo_with_the_nearest_point(tmp_path, capsys):
    source = directions_mod.load(demo.DEFAULT_DIRECTIONS)
    source.steps = [directions_mod.Step(kind="walk", points=[(-0.6, -0.1, 0.0)])]  # the table's centre
    source.scene = str(demo.DEFAULT_DIRECTIONS.parent / source.scene)
    path = source.save(tmp_path / "into_table.json")
    assert demo.main(["--directions", str(path), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "inside object 'Table.001'" in err and "nearest reachable point" in err
