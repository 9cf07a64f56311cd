"""The bundled default room: a furnished 7 x 5 m bed-sitting room where a person can walk
around every piece, sit (sofa, chair, armchair) and lie (bed). Fixed sizes and poses, so the
bundled file can be regenerated exactly (examples/rooms/make_default_room.py)."""
from __future__ import annotations

import numpy as np

from core.scene.furniture import (make_armchair, make_bed, make_chair, make_desk, make_sofa,
                                  make_table)
from core.scene.model import Scene
from core.scene.synthetic import _floor, _walls

ROOM_SIZE = (7.0, 5.0)


def build_default_room() -> Scene:
    """The default room, centred on the origin: x in [-3.5, 3.5], y in [-2.5, 2.5]."""
    deg = np.pi / 180
    layout = [  # (name, piece in its own frame facing +Y, rotation, position)
        ("Bed.001", make_bed(width=1.6, length=2.05, mattress_top=0.55, headboard_height=1.05,
                             base="solid"), 180 * deg, (2.1, 1.42)),
        ("Sofa.001", make_sofa(width=2.1, depth=0.9, seats=3, base="legs"), 0.0, (-1.8, -2.0)),
        ("Table.001", make_table(width=1.0, height=0.75, round_top=True, base="solid"),
         0.0, (-0.6, -0.1)),
        ("Desk.001", make_desk(width=1.2, depth=0.6, height=0.75, base="legs"), -90 * deg,
         (-3.15, 1.3)),
        ("Chair.001", make_chair(seat_width=0.52, seat_depth=0.46, seat_height=0.46,
                                 back_height=0.9, arms=True, arm_height=0.66), 180 * deg,
         (-0.8, 2.15)),
        ("Chair.002", make_chair(seat_width=0.45, seat_depth=0.45, seat_height=0.47,
                                 back_height=0.95, round_legs=True), 90 * deg, (-2.5, 1.3)),
        ("Armchair.001", make_armchair(width=0.85, depth=0.85, seat_height=0.42,
                                       back_height=0.9), 60 * deg, (2.3, -1.4)),
    ]
    objects = [piece.placed(angle, offset).to_scene_object(name)
               for name, piece, angle, offset in layout]
    lo = -np.asarray(ROOM_SIZE) / 2
    hi = np.asarray(ROOM_SIZE) / 2
    return Scene(objects=objects + _walls(lo, hi), floor=_floor(lo, hi), name="default_room",
                 metadata={"generator": "default_room", "size": list(ROOM_SIZE)})
