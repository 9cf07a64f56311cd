"""Directing through the add-on's operators: clicking goals (the click session fed with
simulated events and real ray-casts), markers that carry their goals, sit/lie checks,
editing the step list, the character's start."""
import math

import bpy
import pytest

from conftest import add_box, addon_module, top_down_ray


def _session(scene, step_index=None):
    raycast = addon_module("blender_addon.raycast")
    directing_ops = addon_module("blender_addon.directing_ops")
    d = scene.dimos
    if step_index is None:
        step = d.steps.add()
        step.kind = "walk"
        step_index = len(d.steps) - 1
    return raycast.ClickSession(scene, bpy.context.evaluated_depsgraph_get(), top_down_ray,
                                on_point=lambda hit: directing_ops.add_goal(scene, step_index, hit.location)), step_index


def test_clicks_on_the_floor_add_goals_with_markers(room):
    scene, objects = room
    session, index = _session(scene)
    assert session.handle("LEFTMOUSE", "PRESS", (-1.5, 1.0)) == "RUNNING_MODAL"
    assert session.handle("MIDDLEMOUSE", "PRESS", (0, 0)) == "PASS_THROUGH"  # orbiting stays possible
    assert session.handle("LEFTMOUSE", "PRESS", (1.5, -1.0)) == "RUNNING_MODAL"
    assert session.handle("RET", "PRESS") == "FINISHED"
    step = scene.dimos.steps[index]
    assert len(step.goals) == 2
    # The ray hit the floor's top face at z = 0, not the ray's origin or the floor's bottom.
    assert step.goals[0].location[:] == pytest.approx((-1.5, 1.0, 0.0), abs=1e-5)
    markers = bpy.data.collections["DIMOS Goals"].objects
    assert [m.name for m in markers] == ["Goal 1.1", "Goal 1.2"]
    assert step.goals[1].marker == markers["Goal 1.2"]


def test_goals_follow_their_markers(room):
    scene, _ = room
    properties = addon_module("blender_addon.properties")
    session, index = _session(scene)
    session.handle("LEFTMOUSE", "PRESS", (-1.0, 1.0))
    goal = scene.dimos.steps[index].goals[0]
    goal.marker.location = (0.5, -1.5, 0.0)
    bpy.context.view_layer.update()
    assert properties.goal_location(goal) == pytest.approx((0.5, -1.5, 0.0))


def test_clicks_on_walls_or_outside_are_rejected_with_a_reason(room):
    scene, objects = room
    session, index = _session(scene)
    # A slanted ray that hits the side of the wall first.
    session.ray_from_coord = lambda coord: ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0))
    session.handle("LEFTMOUSE", "PRESS", (0, 0))
    assert "steep face of 'Wall N'" in session.message
    session.ray_from_coord = top_down_ray
    session.handle("LEFTMOUSE", "PRESS", (30.0, 30.0))
    assert "nothing under the cursor" in session.message
    assert len(scene.dimos.steps[index].goals) == 0
    assert session.handle("ESC", "PRESS") == "CANCELLED"


def test_clicks_go_through_markers_and_the_character(room):
    scene, objects = room
    character = add_box("Character", (0.4, 0.3, 1.7), (-1.0, 1.0, 0.85))
    scene.dimos.character.placed = character
    raycast = addon_module("blender_addon.raycast")
    hit, reason = raycast.ray_cast_floor(scene, bpy.context.evaluated_depsgraph_get(), (-1.0, 1.0, 5.0),
                                         (0, 0, -1), character=character)
    assert reason is None and hit.object_name == "Floor"
    hit, _ = raycast.ray_cast_floor(scene, bpy.context.evaluated_depsgraph_get(), (-1.0, 1.0, 5.0), (0, 0, -1))
    assert hit.object_name == "Character"  # without the exclusion the character's head is "floor"


def test_the_modal_operator_needs_a_viewport(room):
    # Background mode has no window, so the operator's poll refuses; its logic is the session above.
    with pytest.raises(RuntimeError, match="context is incorrect"):
        bpy.ops.dimos.click_goals("INVOKE_DEFAULT")


def _select(obj):
    bpy.context.view_layer.objects.active = obj


def test_sit_and_lie_steps_check_the_picked_object(room):
    scene, objects = room
    _select(objects["Chair"])
    assert bpy.ops.dimos.step_add(kind="sit") == {"FINISHED"}
    _select(objects["Bed"])
    assert bpy.ops.dimos.step_add(kind="lie") == {"FINISHED"}
    steps = scene.dimos.steps
    assert [(s.kind, s.target.name) for s in steps] == [("sit", "Chair"), ("lie", "Bed")]


@pytest.mark.parametrize("name, kind, reason", [
    ("Table", "sit", "no seat at a plausible height"),
    ("Table", "lie", "too small for a mattress"),
    ("Chair", "lie", "too small for a mattress"),
    ("Wall N", "sit", "no seat at a plausible height"),
])
def test_unusable_objects_are_refused_with_the_reason(room, name, kind, reason):
    scene, objects = room
    _select(objects[name])
    messages = []
    with pytest.raises(RuntimeError) as error:
        bpy.ops.dimos.step_add(kind=kind)
    assert reason in str(error.value) and f"'{name}'" in str(error.value)
    assert len(scene.dimos.steps) == 0


def test_a_covered_surface_and_missing_pick_are_refused(room):
    scene, objects = room
    shelf = add_box("Shelf", (0.8, 0.5, 0.05), (1.0, -1.2, 0.45))
    top = add_box("ShelfTop", (0.8, 0.5, 0.05), (1.0, -1.2, 0.8))
    _select(shelf)
    bpy.ops.object.select_all(action="DESELECT")
    shelf.select_set(True)
    top.select_set(True)
    with bpy.context.temp_override(active_object=shelf, selected_editable_objects=[shelf, top]):
        bpy.ops.object.join()
    _select(shelf)
    with pytest.raises(RuntimeError, match="covered by another part"):
        bpy.ops.dimos.step_add(kind="sit")
    bpy.context.view_layer.objects.active = None
    with pytest.raises(RuntimeError, match="pick the object to sit on first"):
        bpy.ops.dimos.step_add(kind="sit")


def test_steps_are_reordered_edited_and_removed_with_their_markers(room):
    scene, objects = room
    session, walk = _session(scene)
    session.handle("LEFTMOUSE", "PRESS", (-1.5, 1.0))
    session.handle("LEFTMOUSE", "PRESS", (-1.5, -0.5))
    scene.dimos.active_step = 0
    assert bpy.ops.dimos.step_add(kind="wait", seconds=3.0) == {"FINISHED"}
    assert bpy.ops.dimos.step_add(kind="stand_up") == {"FINISHED"}
    d = scene.dimos
    assert [s.kind for s in d.steps] == ["walk", "wait", "stand_up"]
    assert bpy.ops.dimos.step_move(index=0, direction="DOWN") == {"FINISHED"}
    assert [s.kind for s in d.steps] == ["wait", "walk", "stand_up"]
    assert d.steps[1].goals[0].marker.name == "Goal 2.1"  # markers renamed in step order
    d.steps[0].seconds = 1.5
    assert addon_module("blender_addon.properties").step_label(d.steps[0]) == "Wait 1.5 s"
    assert bpy.ops.dimos.goal_remove(step=1, goal=0) == {"FINISHED"}
    assert len(d.steps[1].goals) == 1 and len(bpy.data.collections["DIMOS Goals"].objects) == 1
    assert bpy.ops.dimos.step_remove(index=1) == {"FINISHED"}
    assert [s.kind for s in d.steps] == ["wait", "stand_up"]
    assert len(bpy.data.collections["DIMOS Goals"].objects) == 0


def test_start_from_the_cursor_and_from_a_placed_character(room):
    scene, objects = room
    scene.cursor.location = (-1.5, 0.5, 0.0)
    scene.cursor.rotation_euler = (0.0, 0.0, math.pi / 2)  # local -Y now points along world +X
    assert bpy.ops.dimos.start_from_cursor() == {"FINISHED"}
    ch = scene.dimos.character
    assert ch.start_location[:] == pytest.approx((-1.5, 0.5, 0.0))
    assert ch.start_heading == pytest.approx(0.0, abs=1e-6)
    body = add_box("Body", (0.4, 0.3, 1.7), (1.0, -1.0, 0.85))
    body.rotation_euler = (0.0, 0.0, math.pi)  # faces +Y
    bpy.context.view_layer.update()
    _select(body)
    assert bpy.ops.dimos.start_from_object() == {"FINISHED"}
    assert ch.placed == body
    assert ch.start_heading == pytest.approx(math.pi / 2, abs=1e-6)


def test_nothing_changes_in_the_scene_without_an_action(room):
    scene, objects = room
    before = sorted(o.name for o in bpy.data.objects)
    _select(objects["Table"])
    with pytest.raises(RuntimeError):
        bpy.ops.dimos.step_add(kind="sit")  # refused: no step, no marker, no object
    assert sorted(o.name for o in bpy.data.objects) == before
    assert "DIMOS Goals" not in bpy.data.collections
