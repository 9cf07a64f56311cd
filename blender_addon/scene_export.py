"""Export for a job: the visible room geometry (modifiers applied, world space, without the
character, markers and previews) and the directions, into a job folder."""
from pathlib import Path

import bpy

from ..core.errors import InputError, SceneError
from ..core.jobs.directions import Character, Directions, Step
from .core_link import link_core
from .mesh_data import evaluated_world_mesh
from .properties import character_betas, goal_location, step_label
from .raycast import excluded_from_picking

SCENE_FOLDER = "scene"
DIRECTIONS_FILE = "directions.json"


def exported_objects(context, character=None) -> list:
    """The objects that make the room, in a stable order."""
    view_layer = context.view_layer
    chosen = []
    for obj in context.scene.objects:
        if obj.type != "MESH" or not obj.visible_get(view_layer=view_layer):
            continue
        if excluded_from_picking(obj, character):
            continue
        chosen.append(obj)
    return sorted(chosen, key=lambda o: o.name)


def export_scene(context, folder: Path, character=None) -> Path:
    """Write the room into `folder` (scene.json + scene.npz); returns scene.json's path."""
    link_core()
    from core.scene.export_format import ExportedObject, write_scene_export

    depsgraph = context.evaluated_depsgraph_get()
    objects, empty = [], []
    for obj in exported_objects(context, character):
        vertices, triangles = evaluated_world_mesh(obj, depsgraph)
        if len(triangles) == 0:
            empty.append(obj.name)
            continue
        category = obj.get("dimos_category")
        objects.append(ExportedObject(name=obj.name, vertices=vertices, faces=triangles,
                                      category=category if isinstance(category, str) and category else None))
    if not objects:
        detail = f" (without faces: {', '.join(empty)})" if empty else ""
        raise SceneError(f"scene '{context.scene.name}' has no visible mesh objects to export{detail}: "
                         "the room needs at least a floor (markers and the character are left out)")
    source = {"application": "Blender " + bpy.app.version_string,
              "file": bpy.path.basename(bpy.data.filepath) or "(unsaved)", "scene": context.scene.name}
    return write_scene_export(folder, objects, source=source)


def directions_from_scene(scene, steps=None) -> Directions:
    """The panel's directions as the core reads them. Problems name the step."""
    d = scene.dimos
    ch = d.character
    start = ch.placed.matrix_world.translation if ch.placed is not None else ch.start_location
    character = Character(betas=character_betas(ch), gender=ch.gender, style=ch.style,
                          start=(float(start[0]), float(start[1])), heading=float(ch.start_heading))
    steps_out = []
    for i, step in enumerate(d.steps):
        where = f"step {i + 1} ({step_label(step)})"
        if step.kind == "walk":
            if not step.goals:
                raise InputError(f"{where} has no goals: click goals on the floor or remove the step")
            steps_out.append(Step("walk", points=[tuple(float(c) for c in goal_location(g)) for g in step.goals]))
        elif step.kind in ("sit", "lie"):
            if step.target is None or step.target.name not in bpy.data.objects:
                raise InputError(f"{where} has no object: pick the object to {step.kind} on")
            steps_out.append(Step(step.kind, object=step.target.name))
        elif step.kind == "wait":
            steps_out.append(Step("wait", seconds=float(step.seconds)))
        else:
            steps_out.append(Step("stand_up"))
    if not steps_out:
        raise InputError("there are no steps yet: add a Walk, Sit, Lie, Stand up or Wait step")
    return Directions(character=character, steps=steps_out, takes=d.takes, seed=d.seed)


def export_job_inputs(context, job_dir: Path, directions: Directions = None) -> Path:
    """Scene and directions into job_dir; returns the directions file."""
    job_dir = Path(job_dir)
    context.view_layer.update()  # objects added or moved by scripts since the last redraw
    directions = directions or directions_from_scene(context.scene)
    character = context.scene.dimos.character.placed
    export_scene(context, job_dir / SCENE_FOLDER, character)
    directions.scene = f"{SCENE_FOLDER}/scene.json"
    return directions.save(job_dir / DIRECTIONS_FILE)
