"""Foxglove messages in their JSON encoding, checked against Foxglove's own schemas.

Each builder returns a plain dict to pass to ``McapRecorder.log`` with
``schema_name="foxglove.<Name>"``. Times are ``{"sec", "nsec"}``, vectors ``{x, y, z}``,
quaternions ``{x, y, z, w}`` and colours ``{r, g, b, a}`` in 0..1. Every required field
is present, with empty lists for unused primitives. The schemas are vendored from npm
``@foxglove/schemas`` (see ``harness/schemas/README.md``).
"""

import functools
import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import orjson

Vector = Sequence[float]  #: (x, y, z); a NumPy array works too
Color = Sequence[float]  #: (r, g, b) or (r, g, b, a), each in 0..1
#: (parent, child, translation, rotation xyzw)
Transform = tuple[str, str, Vector, Vector]

LINE_STRIP, LINE_LOOP = 0, 1
_DELETE_MATCHING_ID, _DELETE_ALL = 0, 1


def _load_schemas() -> dict[str, dict]:
    folder = Path(__file__).with_name("schemas")
    schemas = (json.loads(p.read_text()) for p in sorted(folder.glob("*.json")))
    return {schema["title"]: schema for schema in schemas}


#: Vendored JSON schemas by Foxglove name, e.g. ``SCHEMAS["foxglove.SceneUpdate"]``.
SCHEMAS: dict[str, dict] = _load_schemas()


@functools.cache
def _validator(name: str) -> Any:
    import jsonschema  # test/CI dependency only

    schema = SCHEMAS[name]
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema)


def validate(name: str, message: dict) -> None:
    """Raise ``jsonschema.ValidationError`` unless ``message`` is a valid ``name``.

    Needs the ``jsonschema`` package (the ``test`` extra); nothing else here does.
    """
    _validator(name).validate(message)


def _time(t_s: float) -> dict:
    sec, nsec = divmod(round(t_s * 1e9), 1_000_000_000)
    return {"sec": int(sec), "nsec": int(nsec)}


def timestamp(t_s: float) -> dict:
    """A Foxglove time ``{"sec", "nsec"}`` for ``t_s`` seconds (not negative)."""
    if t_s < 0:
        raise ValueError(f"a Foxglove timestamp cannot be negative, got {t_s} s")
    return _time(t_s)


def _vector(v: Vector) -> dict:
    x, y, z = (float(c) for c in v)
    return {"x": x, "y": y, "z": z}


def _quaternion(q: Vector) -> dict:
    x, y, z, w = (float(c) for c in q)
    return {"x": x, "y": y, "z": z, "w": w}


def _color(c: Color) -> dict:
    r, g, b, *a = (float(v) for v in c)
    if len(a) > 1:
        raise ValueError(f"a colour has 3 or 4 components, got {len(a) + 3}")
    return {"r": r, "g": g, "b": b, "a": a[0] if a else 1.0}


def _pose(position: Vector, rotation_xyzw: Vector = (0.0, 0.0, 0.0, 1.0)) -> dict:
    return {"position": _vector(position), "orientation": _quaternion(rotation_xyzw)}


def frame_transforms(t_s: float, transforms: Iterable[Transform]) -> dict:
    """A ``foxglove.FrameTransforms``, each transform placing child in parent at t_s."""
    stamp = timestamp(t_s)
    return {
        "transforms": [
            {
                "timestamp": stamp,
                "parent_frame_id": parent,
                "child_frame_id": child,
                "translation": _vector(translation),
                "rotation": _quaternion(rotation),
            }
            for parent, child, translation, rotation in transforms
        ]
    }


class BodyTransforms:
    """The JSON bytes of a ``foxglove.FrameTransforms`` placing a fixed list of
    bodies in one parent, built from whole arrays at once (it runs every visual
    frame, for every body of the robot).

    The message is ``frame_transforms``'s with its numbers in single precision
    (seven significant digits: a tenth of a micrometre on a metre, for a picture),
    which formats them three times faster and writes a quarter fewer bytes. The
    message's fixed text is laid out once per body, and each frame fills in its
    timestamp and the numbers, all formatted by one ``orjson`` call.
    """

    def __init__(self, parent: str, children: Sequence[str]):
        """The template for ``children`` (n names) placed in ``parent``."""
        def one(child: str) -> bytes:
            names = orjson.dumps({"parent_frame_id": parent, "child_frame_id": child})
            return (b'{"timestamp":%b,' + names[1:-1].replace(b"%", b"%%")
                    + b',"translation":{"x":%b,"y":%b,"z":%b},'
                    b'"rotation":{"x":%b,"y":%b,"z":%b,"w":%b}}')
        self._template = b'{"transforms":[' + b",".join(one(c) for c in children) + b"]}"
        self._n = len(children)

    def __call__(self, t_s: float, positions: np.ndarray, quats_wxyz: np.ndarray) -> bytes:
        """The message at ``t_s`` [s]: positions (n, 3) [m] and quaternions (n, 4)
        in MuJoCo's order (w, x, y, z)."""
        n = self._n
        numbers = np.empty((n, 7), dtype=np.float32)
        numbers[:, :3], numbers[:, 3:6], numbers[:, 6] = (
            positions, quats_wxyz[:, 1:], quats_wxyz[:, 0])
        texts = orjson.dumps(numbers.ravel(), option=orjson.OPT_SERIALIZE_NUMPY)[1:-1].split(b",")
        values = [orjson.dumps(timestamp(t_s))] * (8 * n)  # each body's stamp, then its numbers
        for k in range(7):
            values[k + 1::8] = texts[k::7]
        return self._template % tuple(values)


def deletion(t_s: float, id: str | None = None) -> dict:
    """A ``foxglove.SceneEntityDeletion`` of entity ``id``, or of all if it is None."""
    kind = _DELETE_ALL if id is None else _DELETE_MATCHING_ID
    return {"timestamp": timestamp(t_s), "type": kind, "id": id or ""}


def scene_update(entities: Iterable[dict], deletions: Iterable[dict] = ()) -> dict:
    """A ``foxglove.SceneUpdate``; its deletions (see ``deletion``) apply first."""
    return {"deletions": list(deletions), "entities": list(entities)}


def scene_entity(
    t_s: float,
    frame_id: str,
    id: str,
    *,
    cubes: Iterable[dict] = (),
    spheres: Iterable[dict] = (),
    lines: Iterable[dict] = (),
    arrows: Iterable[dict] = (),
    cylinders: Iterable[dict] = (),
    lifetime_s: float = 0.0,
    frame_locked: bool = False,
) -> dict:
    """A ``foxglove.SceneEntity`` in ``frame_id``; it replaces one with the same id.

    ``lifetime_s = 0`` keeps it until replaced; ``frame_locked`` makes it follow its
    frame as transforms arrive.
    """
    return {
        "timestamp": timestamp(t_s),
        "frame_id": frame_id,
        "id": id,
        "lifetime": _time(lifetime_s),
        "frame_locked": frame_locked,
        "metadata": [],
        "arrows": list(arrows),
        "cubes": list(cubes),
        "spheres": list(spheres),
        "cylinders": list(cylinders),
        "lines": list(lines),
        "triangles": [],
        "texts": [],
        "models": [],
    }


def cube(position: Vector, size: Vector, color: Color, yaw: float = 0.0,
         rotation_xyzw: Vector | None = None) -> dict:
    """A ``foxglove.CubePrimitive``: centre, full extents, and yaw about z [rad]
    (or any orientation ``rotation_xyzw``, which then replaces the yaw)."""
    rotation = (rotation_xyzw if rotation_xyzw is not None
                else (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))
    return {
        "pose": _pose(position, rotation),
        "size": _vector(size),
        "color": _color(color),
    }


def sphere(position: Vector, diameter: float, color: Color) -> dict:
    """A ``foxglove.SpherePrimitive`` centred at ``position``."""
    d = float(diameter)
    return {"pose": _pose(position), "size": _vector((d, d, d)), "color": _color(color)}


def cylinder(position: Vector, size: Vector, color: Color,
             rotation_xyzw: Vector = (0.0, 0.0, 0.0, 1.0)) -> dict:
    """A ``foxglove.CylinderPrimitive``: centre, bounding box ``size`` (diameters
    along its x and y, length along its z: the flat faces are normal to z), and
    orientation; straight (both scales 1)."""
    return {
        "pose": _pose(position, rotation_xyzw),
        "size": _vector(size),
        "bottom_scale": 1.0,
        "top_scale": 1.0,
        "color": _color(color),
    }


def _line(kind: int, points: Iterable[Vector], color: Color, thickness: float) -> dict:
    return {
        "type": kind,
        "pose": _pose((0.0, 0.0, 0.0)),
        "thickness": float(thickness),
        "scale_invariant": False,
        "points": [_vector(p) for p in points],
        "color": _color(color),
        "colors": [],
        "indices": [],
    }


def line_strip(points: Iterable[Vector], color: Color, thickness: float) -> dict:
    """A ``foxglove.LinePrimitive`` through ``points``, open; thickness in metres."""
    return _line(LINE_STRIP, points, color, thickness)


def line_loop(points: Iterable[Vector], color: Color, thickness: float) -> dict:
    """A ``foxglove.LinePrimitive`` closed back to its first point (a polygon)."""
    return _line(LINE_LOOP, points, color, thickness)


def _rotation_from_x(direction: Vector) -> tuple[float, float, float, float]:
    """The shortest rotation (x, y, z, w) taking +x onto ``direction``."""
    dx, dy, dz = (float(c) for c in direction)
    norm = math.sqrt(dx * dx + dy * dy + dz * dz)
    if norm == 0.0:
        raise ValueError("an arrow needs a non-zero direction")
    dx, dy, dz = dx / norm, dy / norm, dz / norm
    if dx < -1.0 + 1e-12:  # opposite to +x: half a turn about z
        return (0.0, 0.0, 1.0, 0.0)
    x, y, z, w = 0.0, -dz, dy, 1.0 + dx  # (x̂ × d, 1 + x̂·d), then normalised
    n = math.sqrt(y * y + z * z + w * w)
    return (x, y / n, z / n, w / n)


def arrow(position: Vector, direction: Vector, length: float, color: Color) -> dict:
    """A ``foxglove.ArrowPrimitive`` from ``position``, ``length`` along ``direction``.

    The head is a quarter of the length; the shaft is a tenth of the length wide.
    """
    length = float(length)
    return {
        "pose": _pose(position, _rotation_from_x(direction)),
        "shaft_length": 0.75 * length,
        "shaft_diameter": 0.1 * length,
        "head_length": 0.25 * length,
        "head_diameter": 0.2 * length,
        "color": _color(color),
    }
