"""The directions of a job: which scene, which character, what it should do, how many takes.

Both sides read and write this file: the Blender add-on (numpy < 2, no trimesh) and the core
runtime. So this module uses the standard library only, and imports the core's errors
relatively so that it works inside the installed extension package too.

Validation is strict: every problem is an InputError that names the file and the field
(e.g. ``directions.json: steps[2].seconds must be a positive number, got -1``).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

from ..errors import InputError
from ..mocap.vocabulary import REQUESTABLE_STYLES as STYLES  # the motion model's styles

FORMAT = "dimos-directions"
VERSION = 1

STEP_KINDS = ("walk", "sit", "lie", "stand_up", "wait")
GENDERS = ("neutral", "female", "male")
NUM_BETAS = 10
MAX_TAKES = 32
MAX_WAIT_SECONDS = 600.0
# A point further than this from the origin is almost certainly a unit mistake (cm or mm).
MAX_COORDINATE = 1000.0


@dataclass
class Character:
    """Body shape, motion style and where the character starts.

    `heading` is the direction the body faces, in radians counterclockwise from world +X
    (0 faces +X, pi/2 faces +Y). `start` is the pelvis ground position (x, y) in metres.
    """
    betas: list[float] = field(default_factory=lambda: [0.0] * NUM_BETAS)
    gender: str = "neutral"
    style: str = "any"
    start: tuple[float, float] = (0.0, 0.0)
    heading: float = 0.0

    def to_dict(self) -> dict:
        return {"betas": list(self.betas), "gender": self.gender, "style": self.style,
                "start": list(self.start), "heading": self.heading}


@dataclass
class Step:
    """One thing the character does, in order.

    walk: `points` is the ordered list of (x, y, z) goals on the floor;
    sit / lie: `object` is the name of the scene object;
    wait: `seconds`; stand_up: nothing else.
    """
    kind: str
    points: list[tuple[float, float, float]] = field(default_factory=list)
    object: Optional[str] = None
    seconds: Optional[float] = None

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"kind": self.kind}
        if self.kind == "walk":
            out["points"] = [list(p) for p in self.points]
        elif self.kind in ("sit", "lie"):
            out["object"] = self.object
        elif self.kind == "wait":
            out["seconds"] = self.seconds
        return out


@dataclass
class Directions:
    """A whole job. `scene` is the exported scene file, relative to the directions file
    (None while the directions are only a template, e.g. for the headless command, which
    exports the open .blend itself)."""
    character: Character
    steps: list[Step]
    scene: Optional[str] = None
    takes: int = 1
    seed: int = 0

    def to_dict(self) -> dict:
        return {"format": FORMAT, "version": VERSION, "scene": self.scene,
                "character": self.character.to_dict(),
                "steps": [s.to_dict() for s in self.steps],
                "takes": self.takes, "seed": self.seed}

    def walk_steps(self) -> list[tuple[int, Step]]:
        return [(i, s) for i, s in enumerate(self.steps) if s.kind == "walk"]

    def save(self, path: Union[str, Path]) -> Path:
        path = Path(path)
        # Validate what we write, so a bad file is caught by its author, not by the reader.
        from_dict(self.to_dict(), source=str(path))
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")
        return path


def load(path: Union[str, Path]) -> Directions:
    """Read and validate a directions file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"directions file '{path}' does not exist") from None
    except OSError as exc:
        raise InputError(f"directions file '{path}' cannot be read: {exc.strerror}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})") from None
    return from_dict(data, source=str(path))


def from_dict(data: Any, source: str = "directions") -> Directions:
    """Validate a parsed directions document; errors name `source` and the field."""
    v = _Validator(source)
    if not isinstance(data, dict):
        v.fail("", f"must be a JSON object, got {_kind(data)}")
    v.known_keys("", data, {"format", "version", "scene", "character", "steps", "takes", "seed"})
    if data.get("format", FORMAT) != FORMAT:
        v.fail("format", f"must be '{FORMAT}', got {data.get('format')!r}")
    version = data.get("version", VERSION)
    if version != VERSION:
        v.fail("version", f"must be {VERSION} (this add-on reads version {VERSION}), got {version!r}")
    scene = data.get("scene")
    if scene is not None and (not isinstance(scene, str) or not scene.strip()):
        v.fail("scene", f"must be a file name or null, got {scene!r}")
    character = _character(v, data.get("character", {}))
    steps_data = data.get("steps")
    if not isinstance(steps_data, list):
        v.fail("steps", f"must be a list of steps, got {_kind(steps_data)}")
    if not steps_data:
        v.fail("steps", "is empty: add at least one step (walk, sit, lie, stand_up or wait)")
    steps = [_step(v, f"steps[{i}]", s) for i, s in enumerate(steps_data)]
    takes = v.integer("takes", data.get("takes", 1), 1, MAX_TAKES)
    seed = v.integer("seed", data.get("seed", 0), 0, 2**31 - 1)
    return Directions(character=character, steps=steps, scene=scene, takes=takes, seed=seed)


def _character(v: "_Validator", data: Any) -> Character:
    if not isinstance(data, dict):
        v.fail("character", f"must be an object, got {_kind(data)}")
    v.known_keys("character", data, {"betas", "gender", "style", "start", "heading"})
    betas = data.get("betas", [0.0] * NUM_BETAS)
    if not isinstance(betas, list) or len(betas) != NUM_BETAS:
        v.fail("character.betas", f"must be a list of {NUM_BETAS} numbers, got {_kind(betas)}"
               + (f" of length {len(betas)}" if isinstance(betas, list) else ""))
    betas = [v.number(f"character.betas[{i}]", b, -10.0, 10.0) for i, b in enumerate(betas)]
    gender = v.choice("character.gender", data.get("gender", "neutral"), GENDERS)
    style = v.choice("character.style", data.get("style", "any"), STYLES)
    start = v.point("character.start", data.get("start", [0.0, 0.0]), 2)
    heading = v.number("character.heading", data.get("heading", 0.0), -100.0, 100.0)
    return Character(betas=betas, gender=gender, style=style, start=tuple(start), heading=heading)


def _step(v: "_Validator", where: str, data: Any) -> Step:
    if not isinstance(data, dict):
        v.fail(where, f"must be an object, got {_kind(data)}")
    kind = v.choice(f"{where}.kind", data.get("kind"), STEP_KINDS)
    allowed = {"walk": {"points"}, "sit": {"object"}, "lie": {"object"},
               "stand_up": set(), "wait": {"seconds"}}[kind]
    v.known_keys(where, data, allowed | {"kind"})
    if kind == "walk":
        points = data.get("points")
        if not isinstance(points, list) or not points:
            v.fail(f"{where}.points", f"must be a non-empty list of [x, y, z] goals, got {_kind(points)}")
        return Step(kind, points=[tuple(v.point(f"{where}.points[{j}]", p, 3)) for j, p in enumerate(points)])
    if kind in ("sit", "lie"):
        name = data.get("object")
        if not isinstance(name, str) or not name.strip():
            v.fail(f"{where}.object", f"must name the object to {kind} on, got {name!r}")
        return Step(kind, object=name)
    if kind == "wait":
        seconds = data.get("seconds")
        if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or not seconds > 0:
            v.fail(f"{where}.seconds", f"must be a positive number, got {seconds!r}")
        return Step(kind, seconds=v.number(f"{where}.seconds", seconds, 0.0, MAX_WAIT_SECONDS))
    return Step(kind)


class _Validator:
    def __init__(self, source: str):
        self.source = source

    def fail(self, where: str, problem: str):
        prefix = f"{self.source}: {where} " if where else f"{self.source}: the document "
        raise InputError(prefix + problem)

    def known_keys(self, where: str, data: dict, allowed: set):
        unknown = sorted(set(data) - allowed)
        if unknown:
            self.fail(where or "", f"has unknown field(s) {', '.join(unknown)} (allowed: {', '.join(sorted(allowed))})")

    def number(self, where: str, value: Any, low: float, high: float) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(where, f"must be a finite number, got {value!r}")
        if not low <= value <= high:
            self.fail(where, f"must be between {low:g} and {high:g}, got {value!r}")
        return float(value)

    def integer(self, where: str, value: Any, low: int, high: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(where, f"must be a whole number, got {value!r}")
        if not low <= value <= high:
            self.fail(where, f"must be between {low} and {high}, got {value}")
        return value

    def choice(self, where: str, value: Any, choices: tuple) -> str:
        if value not in choices:
            self.fail(where, f"must be one of {', '.join(choices)}, got {value!r}")
        return value

    def point(self, where: str, value: Any, size: int) -> list[float]:
        if not isinstance(value, (list, tuple)) or len(value) != size:
            self.fail(where, f"must be a list of {size} numbers, got {value!r}")
        return [self.number(f"{where}[{i}]", c, -MAX_COORDINATE, MAX_COORDINATE) for i, c in enumerate(value)]


def _kind(value: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", type(None): "nothing"}.get(
        type(value), type(value).__name__)
