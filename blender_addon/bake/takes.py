"""Takes: every bake of a job's take is its own action on the character.

An action is a take when it carries the custom properties below. Takes keep a fake user so
that the ones not currently shown survive saving the .blend. Switching a take only changes
which action drives the armature; accepting one keeps it and removes the job's other takes,
as a single undo step."""
import bpy

from . import action_compat, character

# Custom properties stored on each take's action.
PROP_JOB = "dimos_job"
PROP_TAKE = "dimos_take"
PROP_CHARACTER = "dimos_character"
PROP_ACCEPTED = "dimos_accepted"


def take_action_name(job: str, take: int) -> str:
    """Action name of take `take` of `job`, e.g. 'kitchen_walk take 2'."""
    return f"{job} take {take}"


def tag_take(action: bpy.types.Action, armature: bpy.types.Object, job: str, take: int) -> None:
    """Mark `action` as take `take` of `job` baked for `armature`."""
    action[PROP_JOB] = job
    action[PROP_TAKE] = int(take)
    action[PROP_CHARACTER] = character.character_id(armature)
    action[PROP_ACCEPTED] = False
    action.use_fake_user = True


def is_take(action) -> bool:
    return action is not None and PROP_JOB in action and PROP_TAKE in action


def list_takes(armature: bpy.types.Object, job: str = None) -> list:
    """The takes baked for `armature` (of `job` only, when given), by job then take number."""
    owner = character.character_id(armature)
    takes = [a for a in bpy.data.actions
             if is_take(a) and a.get(PROP_CHARACTER) == owner
             and (job is None or a[PROP_JOB] == job)]
    return sorted(takes, key=lambda a: (a[PROP_JOB], a[PROP_TAKE]))


def next_take_number(armature: bpy.types.Object, job: str) -> int:
    """1 + the highest take number of `job` already baked for `armature` (1 for the first)."""
    return max((a[PROP_TAKE] for a in list_takes(armature, job)), default=0) + 1


def switch_take(armature: bpy.types.Object, action: bpy.types.Action) -> None:
    """Show take `action` on `armature`."""
    if not is_take(action):
        raise ValueError(f"action '{action.name}' is not a baked take")
    action_compat.assign_action(armature, action)


def accept_take(armature: bpy.types.Object, action: bpy.types.Action, push_undo: bool = True) -> None:
    """Keep take `action` for `armature`: show it, mark it accepted, and remove the other
    takes of the same job. One undo step (named after the take) when push_undo is set;
    operators with the UNDO flag pass False because Blender pushes the step for them."""
    switch_take(armature, action)
    job = action[PROP_JOB]
    for other in list_takes(armature, job):
        if other != action:
            bpy.data.actions.remove(other)
    action[PROP_ACCEPTED] = True
    if push_undo:
        bpy.ops.ed.undo_push(message=f"Accept {action.name}")
