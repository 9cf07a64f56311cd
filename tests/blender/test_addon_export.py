"""Export for a job: the visible room (modifiers applied, world space) without the character,
markers or previews, and the directions file; every error names what is wrong."""
import json

import bpy
import numpy as np
import pytest

from conftest import add_box, addon_module, clear_scene, top_down_ray


def _export(tmp_path):
    scene_export = addon_module("blender_addon.scene_export")
    return scene_export.export_scene(bpy.context, tmp_path / "scene", bpy.context.scene.dimos.character.placed)


def _read(path):
    import core.scene.export_format as export_format  # the alias the add-on installs
    return {o.name: o for o in export_format.read_scene_export(path).objects}


def test_export_is_world_space_with_modifiers_and_without_helpers(room, tmp_path):
    scene, objects = room
    table = objects["Table"]
    table.location.x += 0.25
    array = table.modifiers.new("Array", "ARRAY")
    array.count = 2
    hidden = add_box("Hidden", (0.5, 0.5, 0.5), (1.5, -1.5, 0.25))
    hidden.hide_set(True)
    character = add_box("Character", (0.4, 0.3, 1.7), (-1.0, 1.0, 0.85))
    add_box("Hand", (0.1, 0.1, 0.1), (-1.2, 1.0, 1.0)).parent = character
    scene.dimos.character.placed = character
    addon_module("blender_addon.markers").add_marker(scene, (0, 0, 0), 0, 0)
    bpy.context.view_layer.update()

    exported = _read(_export(tmp_path))
    assert sorted(exported) == ["Bed", "Chair", "Floor", "Table", "Wall E", "Wall N", "Wall S", "Wall W"]
    verts = exported["Table"].vertices
    assert len(verts) == 16 and len(exported["Table"].faces) == 24  # the array doubled the box
    assert verts[:, 0].min() == pytest.approx(-0.25, abs=1e-5)  # moved by 0.25, in world space
    assert verts[:, 0].max() == pytest.approx(1.75, abs=1e-5)   # two copies of a 1 m box side by side


def test_open_and_non_manifold_meshes_are_exported_as_they_are(room, tmp_path):
    scene, _ = room
    rug = bpy.data.meshes.new("Rug")
    rug.from_pydata([(0, 0, 0.001), (1, 0, 0.001), (1, 1, 0.001), (0, 1, 0.001), (2, 2, 0.001)], [(2, 4)],
                    [(0, 1, 2, 3)])  # a single quad plus a loose edge: not manifold
    obj = bpy.data.objects.new("Rug", rug)
    scene.collection.objects.link(obj)
    exported = _read(_export(tmp_path))
    assert len(exported["Rug"].faces) == 2 and len(exported["Rug"].vertices) == 5


def test_an_empty_scene_cannot_be_exported(addon, tmp_path):
    clear_scene()
    from core.errors import SceneError
    with pytest.raises(SceneError, match="no visible mesh objects"):
        _export(tmp_path)
    add_box("Floor", (1, 1, 0.02), (0, 0, -0.01)).hide_set(True)
    with pytest.raises(SceneError, match="no visible mesh objects"):
        _export(tmp_path)


def test_directions_come_from_the_panel_in_order(room, tmp_path):
    scene, objects = room
    scene_export = addon_module("blender_addon.scene_export")
    d = scene.dimos
    step = d.steps.add()
    step.kind = "walk"
    addon_module("blender_addon.directing_ops").add_goal(scene, 0, (1.0, -1.0, 0.0))
    bpy.context.view_layer.objects.active = objects["Chair"]
    bpy.ops.dimos.step_add(kind="sit")
    bpy.ops.dimos.step_add(kind="stand_up")
    d.character.height, d.character.build, d.character.style = "tall", "slim", "elderly"
    d.character.start_location = (-1.5, 0.5, 0.0)
    d.takes, d.seed = 3, 7
    path = scene_export.export_job_inputs(bpy.context, tmp_path)
    data = json.loads(path.read_text())
    assert data["scene"] == "scene/scene.json" and (tmp_path / "scene" / "scene.npz").is_file()
    assert [s["kind"] for s in data["steps"]] == ["walk", "sit", "stand_up"]
    assert data["steps"][0]["points"] == [pytest.approx([1.0, -1.0, 0.0])]
    assert data["steps"][1]["object"] == "Chair"
    assert data["character"]["betas"][:2] == [1.0, -1.0] and data["character"]["style"] == "elderly"
    assert data["character"]["start"] == pytest.approx([-1.5, 0.5])
    assert (data["takes"], data["seed"]) == (3, 7)
    directions = addon_module("core.jobs.directions")
    assert directions.load(path).steps[1].object == "Chair"


def test_incomplete_steps_are_named(room):
    scene, objects = room
    scene_export = addon_module("blender_addon.scene_export")
    from core.errors import InputError
    with pytest.raises(InputError, match="there are no steps yet"):
        scene_export.directions_from_scene(scene)
    step = scene.dimos.steps.add()
    step.kind = "walk"
    with pytest.raises(InputError, match=r"step 1 \(Walk to 0 goals\) has no goals"):
        scene_export.directions_from_scene(scene)
    step.kind = "lie"
    with pytest.raises(InputError, match="step 1 .* has no object"):
        scene_export.directions_from_scene(scene)


@pytest.mark.parametrize("change, message", [
    (lambda d: d["steps"][0].update(seconds=-1), r"steps\[0\].seconds must be a positive number, got -1"),
    (lambda d: d["steps"][0].update(kind="dance"), r"steps\[0\].kind must be one of"),
    (lambda d: d["character"].update(betas=[0.0] * 3), r"character.betas must be a list of 10 numbers"),
    (lambda d: d.update(takes=0), r"takes must be between 1 and 32"),
    (lambda d: d.update(steps=[]), r"steps is empty"),
    (lambda d: d["character"].update(start=[0, "x"]), r"character.start\[1\] must be a finite number"),
    (lambda d: d.update(colour="red"), r"unknown field\(s\) colour"),
    (lambda d: d["steps"].append({"kind": "walk", "points": [[1e5, 0, 0]]}), r"steps\[1\].points\[0\]\[0\]"),
])
def test_directions_validation_names_the_field(addon, tmp_path, change, message):
    directions = addon_module("core.jobs.directions")
    from core.errors import InputError
    data = {"format": "dimos-directions", "version": 1, "character": {},
            "steps": [{"kind": "wait", "seconds": 2}], "takes": 1, "seed": 0}
    change(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(InputError, match=message) as error:
        directions.load(path)
    assert str(path) in str(error.value)


def test_unreadable_directions_files_are_reported(addon, tmp_path):
    directions = addon_module("core.jobs.directions")
    from core.errors import InputError
    with pytest.raises(InputError, match="does not exist"):
        directions.load(tmp_path / "missing.json")
    (tmp_path / "broken.json").write_text("{\"steps\": [")
    with pytest.raises(InputError, match="not valid JSON"):
        directions.load(tmp_path / "broken.json")
