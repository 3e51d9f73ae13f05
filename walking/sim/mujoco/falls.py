"""When a simulated humanoid counts as fallen, from its ``MjData``.

The limits are the description's (``[fall]`` of ``robot.toml``): the waist origin
below ``fall_height_fraction`` of its standing height above the lower sole frame
(so terrain height does not matter), the waist tilted more than ``fall_tilt``, or
any contact of a robot geom other than a sole (which needs shapes other than the
soles to collide; in the default model only the soles do).
"""

from functools import lru_cache

import mujoco

from walking.robot.description import RobotDescription
from walking.robot.sensors import tilt_of


@lru_cache(maxsize=16)
def _ids(model: mujoco.MjModel, description: RobotDescription
         ) -> tuple[int, tuple[int, ...], frozenset[int]]:
    """The root's body id, the sole frames' site ids and the sole geoms' ids (cached
    for the last few models: a name lookup costs more than the rest of a check)."""
    d = description
    return (model.body(d.root).id, tuple(model.site(leg.sole_frame).id for leg in d.legs),
            frozenset(model.geom(leg.sole_geom).id for leg in d.legs))


def fallen(data: mujoco.MjData, description: RobotDescription,
           stand_height: float | None = None) -> str | None:
    """Why the robot in ``data`` counts as fallen, or None.

    Args:
        data: The simulation state (its ``model`` attribute names the geoms).
        description: The robot (its root, soles and fall limits).
        stand_height: Standing waist height above the soles [m] (default: the
            description's).
    """
    m, d = data.model, description
    stand = d.stand_waist_height if stand_height is None else stand_height
    waist, sole_sites, soles = _ids(m, d)
    sole_z = min(float(data.site_xpos[site][2]) for site in sole_sites)
    if data.xpos[waist][2] - sole_z < d.fall_height_fraction * stand:
        return "waist_low"
    if tilt_of(data.xmat[waist]) > d.fall_tilt:
        return "tilt"
    body = m.geom_bodyid
    for g in data.contact.geom.ravel().tolist():  # each contact's geom1, then geom2
        if body[g] != 0 and g not in soles:
            return f"contact:{mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g)}"
    return None
