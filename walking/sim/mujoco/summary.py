"""Figures of a compiled robot, and the three-mass parameters they give.

Everything is computed from the ``MjModel`` in a keyframe (by default the
standing pose): heights are above the soles (the lower sole frame), the legs are
the subtrees from each leg's ``link`` (the hip pitch joint's child) down, and the
torso is the rest of the robot.
"""

import mujoco
import numpy as np

from walking.models.three_mass import ThreeMassModel
from walking.robot.description import RobotDescription
from walking.sim.mujoco.names import STAND_KEYFRAME


def _geom_top(m: mujoco.MjModel, d: mujoco.MjData, g: int) -> float:
    """Highest world z of a geom, from its axis-aligned box in the geom frame."""
    centre, half = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
    R = d.geom_xmat[g].reshape(3, 3)
    return float(d.geom_xpos[g, 2] + R[2] @ centre + np.abs(R[2]) @ half)


def robot_summary(model: mujoco.MjModel, description: RobotDescription,
                  keyframe: str = STAND_KEYFRAME) -> dict:
    """Masses, sizes and three-mass parameters of a robot in a keyframe pose.

    Args:
        model: The compiled robot.
        description: The robot (its root, legs and soles).
        keyframe: The pose.

    Returns:
        A dict of floats (and small lists): ``total_mass`` [kg], ``n_actuated``,
        ``standing_height`` (highest robot geom above the soles) [m],
        ``waist_height`` [m], ``foot_length``/``foot_width`` [m], ``leg_masses``
        (left, right) [kg], ``torso_mass`` [kg], ``com_height`` (whole body, the
        LIPM's) [m], ``com_offset_from_waist`` (x, y, z) [m], and ``three_mass``:
        ``m_stance``, ``m_swing``, ``m_torso`` [kg], ``z_stance``, ``z_swing``,
        ``z_torso``, ``z_com`` [m], ``leg_com_offsets`` (left, right: x, y of each
        leg's COM from the midpoint of its ankle and hip centres) [m] and
        ``torso_com_offset`` (x, y, z of the torso COM from the waist origin) [m].
    """
    m, r = model, description
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(keyframe).id)
    mujoco.mj_forward(m, d)
    root = m.body(r.root).id
    sole_z = min(float(d.site(leg.sole_frame).xpos[2]) for leg in r.legs)
    total = float(m.body_subtreemass[root])
    com = d.subtree_com[root].copy()

    legs = [m.body(leg.link).id for leg in r.legs]
    leg_mass = [float(m.body_subtreemass[b]) for b in legs]
    leg_com = [d.subtree_com[b].copy() for b in legs]
    torso_mass = total - sum(leg_mass)
    torso_com = (total * com - sum(mi * ci for mi, ci in zip(leg_mass, leg_com,
                                                             strict=True))) / torso_mass
    leg_offsets = []
    for leg, c in zip(r.legs, leg_com, strict=True):
        hip = d.body(leg.hip_link).xpos
        ankle = d.body(leg.ankle_link).xpos
        leg_offsets.append((c - (hip + ankle) / 2)[:2].tolist())
    waist = d.xpos[root]

    robot_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] != 0]
    top = max(_geom_top(m, d, g) for g in robot_geoms)
    sole = m.geom(r.legs[0].sole_geom).size
    return {
        "total_mass": total,
        "n_actuated": len(r.actuated),
        "standing_height": top - sole_z,
        "waist_height": float(waist[2] - sole_z),
        "foot_length": float(2 * sole[0]),
        "foot_width": float(2 * sole[1]),
        "leg_masses": leg_mass,
        "torso_mass": torso_mass,
        "com_height": float(com[2] - sole_z),
        "com_offset_from_waist": (com - waist).tolist(),
        "three_mass": {
            "m_stance": leg_mass[0],
            "m_swing": leg_mass[1],
            "m_torso": torso_mass,
            "z_stance": float(leg_com[0][2] - sole_z),
            "z_swing": float(leg_com[1][2] - sole_z),
            "z_torso": float(torso_com[2] - sole_z),
            "z_com": float(com[2] - sole_z),
            "leg_com_offsets": leg_offsets,
            "torso_com_offset": (torso_com - waist).tolist(),
        },
    }


def three_mass_model(model: mujoco.MjModel, description: RobotDescription,
                     keyframe: str = STAND_KEYFRAME) -> ThreeMassModel:
    """The robot's three-mass model in a keyframe pose (legs from the hip pitch down)."""
    p = robot_summary(model, description, keyframe)["three_mass"]
    return ThreeMassModel(m_stance=p["m_stance"], m_torso=p["m_torso"],
                          m_swing=p["m_swing"], z_stance=p["z_stance"],
                          z_torso=p["z_torso"], z_swing=p["z_swing"])
