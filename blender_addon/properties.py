"""What the directing panel edits, stored in the .blend (Scene.dimos): the character and the
ordered steps. Goals of a walk step are markers (empties) the user may move; a goal's
position is always read from its marker, so goals follow their markers without handlers."""
import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       FloatVectorProperty, IntProperty, PointerProperty, StringProperty)

from ..core.jobs.directions import NUM_BETAS, STYLES

STYLE_ITEMS = [("any", "Any", "Let the motion model choose the style")] + [
    (s, s.replace("-", " ").capitalize(), f"Move in the '{s}' style of the mocap") for s in STYLES if s != "any"]

STEP_KINDS = [
    ("walk", "Walk to", "Walk through goal points clicked on the floor", "FORWARD", 0),
    ("sit", "Sit on", "Sit on the picked object", "EVENT_S", 1),
    ("lie", "Lie on", "Lie on the picked object", "EVENT_L", 2),
    ("stand_up", "Stand up", "Stand up from sitting or lying", "TRIA_UP", 3),
    ("wait", "Wait", "Stay in place for a number of seconds", "TIME", 4),
]

# Height and build presets expressed as SMPL-X shape coefficients. Measured on the
# mannequin body at rest: beta0 = +1 adds about 10 cm of stature (1.72 -> 1.82 m), beta1 = +1
# thickens the torso and limbs while barely changing height.
HEIGHT_PRESETS = [("short", "Short", "About one standard deviation below average height"),
                  ("average", "Average", "Average height"),
                  ("tall", "Tall", "About one standard deviation above average height")]
BUILD_PRESETS = [("slim", "Slim", "Slimmer than average"),
                 ("average", "Average", "Average build"),
                 ("heavy", "Heavy", "Heavier than average")]
HEIGHT_BETA = {"short": -1.0, "average": 0.0, "tall": 1.0}
BUILD_BETA = {"slim": -1.0, "average": 0.0, "heavy": 1.0}


def goal_location(goal) -> tuple:
    """A goal's world position: its marker's if the marker still exists, else the stored one."""
    marker = goal.marker
    if marker is not None and marker.name in bpy.data.objects:
        # matrix_world lags until the depsgraph is evaluated; an unparented marker's location
        # is its world position right away.
        return tuple(marker.location if marker.parent is None else marker.matrix_world.translation)
    return tuple(goal.location)


class DIMOS_PG_goal(bpy.types.PropertyGroup):
    marker: PointerProperty(type=bpy.types.Object, name="Marker",
                            description="The empty that shows this goal; move it to move the goal")
    location: FloatVectorProperty(name="Location", size=3, subtype="TRANSLATION",
                                  description="Where the goal was clicked (used if its marker is deleted)")


class DIMOS_PG_step(bpy.types.PropertyGroup):
    kind: EnumProperty(name="Kind", items=STEP_KINDS, default="walk")
    goals: CollectionProperty(type=DIMOS_PG_goal)
    target: PointerProperty(type=bpy.types.Object, name="Object",
                            description="The object to sit or lie on")
    seconds: FloatProperty(name="Seconds", default=2.0, min=0.1, max=600.0, unit="TIME_ABSOLUTE")
    # Filled by Plan: why a goal cannot be reached and the nearest point that can.
    problem: StringProperty(name="Problem")
    problem_goal: IntProperty(default=-1)
    nearest: FloatVectorProperty(size=3, subtype="TRANSLATION")
    has_nearest: BoolProperty(default=False)


class DIMOS_PG_character(bpy.types.PropertyGroup):
    shape_mode: EnumProperty(name="Shape", items=[
        ("PRESET", "Presets", "Height and build presets"),
        ("BETAS", "Betas", "The ten SMPL-X shape coefficients")], default="PRESET")
    height: EnumProperty(name="Height", items=HEIGHT_PRESETS, default="average")
    build: EnumProperty(name="Build", items=BUILD_PRESETS, default="average")
    betas: FloatVectorProperty(name="Betas", size=NUM_BETAS, min=-5.0, max=5.0, default=[0.0] * NUM_BETAS)
    gender: EnumProperty(name="Body", items=[("neutral", "Neutral", ""), ("female", "Female", ""),
                                             ("male", "Male", "")], default="neutral")
    style: EnumProperty(name="Style", items=STYLE_ITEMS, default="any",
                        description="Motion style of the mocap the model learned (Bandai styles)")
    start_location: FloatVectorProperty(name="Start", size=3, subtype="TRANSLATION")
    start_heading: FloatProperty(name="Heading", subtype="ANGLE",
                                 description="Facing direction, counterclockwise from world +X")
    placed: PointerProperty(type=bpy.types.Object, name="Character",
                            description="A character already in the scene: it starts where it stands "
                                        "and is left out of the exported scene")


class DIMOS_PG_directing(bpy.types.PropertyGroup):
    character: PointerProperty(type=DIMOS_PG_character)
    steps: CollectionProperty(type=DIMOS_PG_step)
    active_step: IntProperty(name="Step", default=0)
    takes: IntProperty(name="Takes", default=1, min=1, max=32,
                       description="How many different takes of the same directions to generate")
    seed: IntProperty(name="Seed", default=0, min=0)


# Plain functions, not methods: in Blender 4.2 a PropertyGroup class with Python methods
# makes the bpy module crash when the interpreter exits.
def step_label(step) -> str:
    if step.kind == "walk":
        return f"Walk to {len(step.goals)} goal{'s' if len(step.goals) != 1 else ''}"
    if step.kind in ("sit", "lie"):
        verb = "Sit on" if step.kind == "sit" else "Lie on"
        return f"{verb} {step.target.name if step.target else '(no object)'}"
    if step.kind == "wait":
        return f"Wait {step.seconds:g} s"
    return "Stand up"


def character_betas(character) -> list:
    if character.shape_mode == "BETAS":
        return [float(b) for b in character.betas]
    betas = [0.0] * NUM_BETAS
    betas[0] = HEIGHT_BETA[character.height]
    betas[1] = BUILD_BETA[character.build]
    return betas


_CLASSES = (DIMOS_PG_goal, DIMOS_PG_step, DIMOS_PG_character, DIMOS_PG_directing)


def register():
    for cls in _CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.dimos = PointerProperty(type=DIMOS_PG_directing)


def unregister():
    del bpy.types.Scene.dimos
    for cls in reversed(_CLASSES):
        bpy.utils.unregister_class(cls)
