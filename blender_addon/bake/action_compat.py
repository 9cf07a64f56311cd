"""One interface to actions across Blender 4.2 to 5.0.

- 4.2 and 4.3: an action holds F-curves directly (`action.fcurves`).
- 4.4 and later: slotted, layered actions. An action has slots (one per animated ID) and
  layers -> strips -> channelbags (one per slot) -> F-curves; an ID animated by an action
  must also point at its slot (`animation_data.action_slot`).
- 5.0: the legacy `action.fcurves` proxy is gone; only the layered path works.

Everything else in the bake goes through these functions and never touches either API.
Keyframes are written in bulk (`keyframe_points.add` + `foreach_set`): one call per channel
instead of one `keyframe_insert` per frame, which is what makes a 30 s bake take well under a
second of keyframe writing."""
import bpy
import numpy as np

# By version, not by feature test: 4.3 already has an experimental `Action.layers` with an
# older slot API (`slots.new(for_id=...)`, `id_root`); slotted actions are the real ones from 4.4.
LAYERED_ACTIONS = bpy.app.version >= (4, 4, 0)

# Enum value of 'LINEAR' in Keyframe.interpolation (CONSTANT=0, LINEAR=1, BEZIER=2).
# Dense mocap keys need no Bezier easing; linear keeps values between keys on the chord.
_LINEAR = 1


def new_action(name: str) -> bpy.types.Action:
    """A new, empty action named `name` (Blender appends .001 if it is taken)."""
    return bpy.data.actions.new(name)


def _slot_for(action: bpy.types.Action, owner: bpy.types.ID):
    """The action's slot for `owner`, created on first use (4.4+ only)."""
    id_type = owner.id_type
    for slot in action.slots:
        if slot.target_id_type in (id_type, "UNSPECIFIED"):
            return slot
    return action.slots.new(id_type=id_type, name=owner.name)


def _channelbag(action: bpy.types.Action, owner: bpy.types.ID):
    slot = _slot_for(action, owner)
    layer = action.layers[0] if len(action.layers) else action.layers.new("Layer")
    strip = layer.strips[0] if len(layer.strips) else layer.strips.new(type="KEYFRAME")
    return strip.channelbag(slot, ensure=True)


def assign_action(owner: bpy.types.ID, action) -> None:
    """Make `action` (or None) the active action of `owner`, with the right slot on 4.4+."""
    anim = owner.animation_data or owner.animation_data_create()
    anim.action = action
    if LAYERED_ACTIONS and action is not None:
        anim.action_slot = _slot_for(action, owner)


def active_action(owner: bpy.types.ID):
    """The action currently driving `owner`, or None."""
    anim = owner.animation_data
    return anim.action if anim is not None else None


def new_fcurve(action: bpy.types.Action, owner: bpy.types.ID, data_path: str, index: int,
               group: str) -> bpy.types.FCurve:
    """A new F-curve for `owner`'s property `data_path[index]`, in channel group `group`."""
    if not LAYERED_ACTIONS:
        return action.fcurves.new(data_path, index=index, action_group=group)
    return _channelbag(action, owner).fcurves.new(data_path, index=index, group_name=group)


def action_fcurves(action: bpy.types.Action, owner: bpy.types.ID = None) -> list:
    """All F-curves of `action` (for `owner`'s slot only, when given, on 4.4+)."""
    if not LAYERED_ACTIONS:
        return list(action.fcurves)
    curves = []
    slots = [_slot_for(action, owner)] if owner is not None else list(action.slots)
    for layer in action.layers:
        for strip in layer.strips:
            for slot in slots:
                bag = strip.channelbag(slot)
                if bag is not None:
                    curves.extend(bag.fcurves)
    return curves


def write_keyframes(fcurve: bpy.types.FCurve, frames: np.ndarray, values: np.ndarray) -> None:
    """Replace the keys of `fcurve` with (frames[i], values[i]), linearly interpolated."""
    points = fcurve.keyframe_points
    if len(points):
        points.clear()
    count = len(frames)
    points.add(count)
    co = np.empty((count, 2), dtype=np.float32)
    co[:, 0] = frames
    co[:, 1] = values
    points.foreach_set("co", co.ravel())
    points.foreach_set("interpolation", np.full(count, _LINEAR, dtype=np.int32))
    fcurve.update()


def read_keyframes(fcurve: bpy.types.FCurve) -> tuple:
    """(frames, values) of every key of `fcurve`, as float64 arrays."""
    points = fcurve.keyframe_points
    co = np.empty(len(points) * 2, dtype=np.float32)
    points.foreach_get("co", co)
    co = co.reshape(-1, 2).astype(np.float64)
    return co[:, 0], co[:, 1]
