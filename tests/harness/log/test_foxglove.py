"""Foxglove builders: every message validates against Foxglove's own schemas."""

import copy
import json

import jsonschema
import numpy as np
import pytest

from harness.log import foxglove as fg
from harness.log.reader import LogReader
from harness.log.recorder import McapRecorder, encode

GREY, RED = (0.5, 0.5, 0.5), (1.0, 0.0, 0.0, 0.8)


def _entity(t: float = 0.5) -> dict:
    return fg.scene_entity(
        t,
        "torso",
        "robot",
        cubes=[fg.cube((0.0, 0.0, 0.1), (0.2, 0.1, 0.3), GREY, yaw=0.3)],
        spheres=[fg.sphere(np.array([0.0, 0.0, 0.5]), 0.12, RED)],
        lines=[
            fg.line_loop([(0, 0, 0), (0.2, 0, 0), (0.2, 0.1, 0)], GREY, 0.01),
            fg.line_strip(np.zeros((4, 3)), RED, 0.02),
        ],
        arrows=[fg.arrow((0.0, 0.0, 0.8), (0.0, 1.0, 0.0), 0.5, RED)],
        lifetime_s=0.25,
        frame_locked=True,
    )


def _transforms(t: float = 1.25) -> dict:
    return fg.frame_transforms(
        t,
        [
            ("world", "pelvis", (0.1, 0.0, 0.7), (0.0, 0.0, 0.0, 1.0)),
            (
                "pelvis",
                "l_foot",
                np.array([0.0, 0.1, -0.6]),
                np.array([0.0, 0.0, 0.3826834, 0.9238795]),
            ),
        ],
    )


def test_schemas_are_vendored_and_self_contained():
    assert set(fg.SCHEMAS) >= {
        "foxglove.FrameTransforms",
        "foxglove.SceneUpdate",
        "foxglove.Log",
    }
    for schema in fg.SCHEMAS.values():
        assert "$ref" not in json.dumps(schema)


def test_timestamp_splits_seconds():
    assert fg.timestamp(1.25) == {"sec": 1, "nsec": 250_000_000}
    assert fg.timestamp(0.0) == {"sec": 0, "nsec": 0}
    assert fg.timestamp(2.9999999999) == {"sec": 3, "nsec": 0}
    with pytest.raises(ValueError):
        fg.timestamp(-0.1)


def test_builders_validate():
    fg.validate("foxglove.FrameTransforms", _transforms())
    fg.validate("foxglove.SceneUpdate", fg.scene_update([_entity()]))
    fg.validate(
        "foxglove.SceneUpdate",
        fg.scene_update(
            [fg.scene_entity(0.0, "world", "empty")],
            deletions=[fg.deletion(0.0, "robot"), fg.deletion(0.0)],
        ),
    )
    # What McapRecorder.event writes is a valid foxglove.Log.
    fg.validate(
        "foxglove.Log",
        {
            "timestamp": fg.timestamp(1.0),
            "level": 2,
            "message": "push",
            "name": "tmh",
            "file": "",
            "line": 0,
        },
    )


def test_builders_survive_a_json_round_trip():
    message = fg.scene_update([_entity()])
    assert json.loads(json.dumps(message)) == message


def test_body_transforms_are_frame_transforms_in_single_precision():
    rng = np.random.default_rng(0)
    names = ["pelvis", "l_foot", 'odd "%s" name', "r_foot"]
    positions = rng.normal(size=(4, 3))
    positions[1, 2] = -0.0
    positions[3, 0] = np.nan  # a blown-up simulation: null, as the dict path writes
    quats = rng.normal(size=(4, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    encoder = fg.BodyTransforms("world", names)

    def single(value):
        """Every number of a decoded message rounded to single precision."""
        if isinstance(value, dict):
            return {k: single(v) for k, v in value.items()}
        if isinstance(value, list):
            return [single(v) for v in value]
        return np.float32(value) if isinstance(value, float) else value

    def expected(t, positions):
        return single(json.loads(encode(fg.frame_transforms(t, [
            ("world", n, p, (*q[1:], q[0]))
            for n, p, q in zip(names, positions, quats, strict=True)]))))

    for t in (0.0, 1.25, 7.000000001):
        assert single(json.loads(encoder(t, positions, quats))) == expected(t, positions)
    assert json.loads(encoder(0.5, positions, quats))["transforms"][3]["translation"]["x"] is None
    finite = np.nan_to_num(positions)
    fg.validate("foxglove.FrameTransforms", json.loads(encoder(0.5, finite, quats)))
    strided = np.vstack([positions, positions])[::2]  # a view, as MuJoCo's data.xpos[1:] is
    assert single(json.loads(encoder(0.5, strided, quats))) == expected(0.5, strided)
    text = encoder(0.5, finite, quats).decode()
    assert f'"x":{str(np.float32(finite[0, 0]))}' in text  # seven digits, not seventeen


def test_entity_fields():
    entity = _entity()
    assert entity["lifetime"] == {"sec": 0, "nsec": 250_000_000}
    assert entity["frame_locked"] is True
    assert (
        entity["cylinders"]
        == entity["texts"]
        == entity["models"]
        == entity["metadata"]
        == []
    )
    assert [line["type"] for line in entity["lines"]] == [1, 0]
    assert entity["spheres"][0]["size"] == {"x": 0.12, "y": 0.12, "z": 0.12}
    assert entity["spheres"][0]["color"]["a"] == 0.8
    assert entity["cubes"][0]["color"]["a"] == 1.0
    assert fg.deletion(0.0, "robot")["type"] == 0 and fg.deletion(0.0)["type"] == 1


def _rotate(q: dict, v: np.ndarray) -> np.ndarray:
    u, w = np.array([q["x"], q["y"], q["z"]]), q["w"]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


@pytest.mark.parametrize(
    "direction",
    [(1, 0, 0), (0, 1, 0), (0, 0, -2), (-1, 0, 0), (-1, 1e-9, 0), (0.3, -0.4, 1.2)],
)
def test_arrow_points_along_direction(direction):
    a = fg.arrow((0, 0, 0), direction, 0.5, RED)
    q = a["pose"]["orientation"]
    assert np.isclose(q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2, 1.0)
    d = np.asarray(direction, float)
    np.testing.assert_allclose(
        _rotate(q, np.array([1.0, 0, 0])), d / np.linalg.norm(d), atol=1e-6
    )
    assert a["shaft_length"] + a["head_length"] == pytest.approx(0.5)


def test_cube_yaw_is_about_z():
    q = fg.cube((0, 0, 0), (1, 1, 1), GREY, yaw=np.pi / 2)["pose"]["orientation"]
    np.testing.assert_allclose(_rotate(q, np.array([1.0, 0, 0])), [0, 1, 0], atol=1e-12)


def test_arrow_needs_a_direction():
    with pytest.raises(ValueError):
        fg.arrow((0, 0, 0), (0, 0, 0), 1.0, RED)


def test_invalid_messages_fail():
    broken = copy.deepcopy(fg.scene_update([_entity()]))
    del broken["entities"][0]["cylinders"]
    with pytest.raises(jsonschema.ValidationError):
        fg.validate("foxglove.SceneUpdate", broken)
    broken = _transforms()
    del broken["transforms"][0]["rotation"]["w"]
    with pytest.raises(jsonschema.ValidationError):
        fg.validate("foxglove.FrameTransforms", broken)
    with pytest.raises(jsonschema.ValidationError):
        fg.validate(
            "foxglove.Log",
            {
                "timestamp": fg.timestamp(0),
                "level": 9,
                "message": "x",
                "name": "",
                "file": "",
                "line": 0,
            },
        )
    with pytest.raises(KeyError):
        fg.validate("foxglove.Nope", {})


def test_recorded_foxglove_channels_validate(tmp_path):
    path = tmp_path / "log.mcap"
    with McapRecorder(path) as rec:
        rec.log(
            "/scene",
            0.0,
            fg.scene_update([_entity(0.0)]),
            schema_name="foxglove.SceneUpdate",
        )
        for k in range(50):
            t = 0.02 * k
            rec.log("/tf", t, _transforms(t), schema_name="foxglove.FrameTransforms")
            rec.log("/tmh/state", t, {"com": [t, 0.0, 0.7]})
        rec.event(0.3, "push start")
        rec.event(0.5, "fall detected", "error")
    checked: dict[str, int] = {}
    reader = LogReader(path)
    for schema, channel, message in reader.messages():
        if schema.name.startswith("foxglove."):
            fg.validate(schema.name, json.loads(message.data))
            checked[channel.topic] = checked.get(channel.topic, 0) + 1
    assert not reader.truncated and not reader.corrupt
    assert checked == {"/scene": 1, "/tf": 50, "/events": 2}
