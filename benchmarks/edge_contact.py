"""Does MuJoCo's box-box collider hold a sole still across a tile's edge?

A sole box of the packaged COMAN (its size, friction, condim and ``solref``), as a
free body carrying half the robot's weight, is set down across the edge between
a tile and one 12.5 mm lower, at several yaws to the edge, and left alone for 3
s. For each pose this prints how many contacts MuJoCo found per step over the
last 2 s and how far the resting box crept (yaw [rad], xy [m]), once with the
sole a box (MuJoCo's dedicated box-box collider, as the robot has it) and once a
mesh of the same eight corners (its general convex collider). A box resting on
three points should keep three contacts and not move. ``docs/terrain.md`` ("More
ideas") has the figures and what walking on the tiles made of them. Run from
the repository root (a few seconds):

    python benchmarks/edge_contact.py
"""

import harness  # noqa: F401  (pins NumPy's and OpenBLAS's kernels, as tmh does, before NumPy)

# isort: split

import collections

import mujoco  # noqa: TID251 (a study of MuJoCo's colliders themselves, no robot glue)
import numpy as np

from walking.robot.description import load_description
from walking.robot.kinematics import sole_box

STEP_M = 0.0125  # the lower tile's top below the higher one's
POSES = ((-0.03, 0.0), (-0.03, 0.3), (-0.03, 0.6), (0.0, 0.3), (-0.12, 0.3))  # x [m], yaw


def model_xml(mesh: bool) -> str:
    """The two tiles and a free sole (a box, or a mesh of the box's corners)."""
    d = load_description()
    half = sole_box(d, d.legs[0])[1]
    corners = " ".join(f"{sx * half[0]} {sy * half[1]} {sz * half[2]}"
                       for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1))
    contact = (f'friction="{" ".join(map(str, d.friction))}" condim="{d.condim}" '
               f'solref="{" ".join(map(str, d.sole_solref))}" priority="1"')
    mass = 0.5 * sum(link.mass for link in d.links.values())
    shape = ('type="mesh" mesh="sole"' if mesh
             else f'type="box" size="{half[0]} {half[1]} {half[2]}"')
    return f"""
<mujoco>
 <option timestep="0.001"/>
 <asset><mesh name="sole" vertex="{corners}"/></asset>
 <worldbody>
  <geom type="box" size="0.1 0.2 {STEP_M}" pos="-0.1 0 {STEP_M}"/>
  <geom type="box" size="0.1 0.2 {2 * STEP_M}" pos="0.1 0 {2 * STEP_M}"/>
  <body pos="0 0 0.08"><freejoint/><geom {shape} mass="{mass}" {contact}/></body>
 </worldbody>
</mujoco>"""


def yaw_of(data: mujoco.MjData) -> float:
    R = data.xmat[1].reshape(3, 3)
    return float(np.arctan2(R[1, 0], R[0, 0]))


def rest(model: mujoco.MjModel, x: float, yaw: float) -> tuple[dict, float, np.ndarray]:
    """Contacts per step over the last 2 of 3 s, and the yaw and xy crept in them."""
    data = mujoco.MjData(model)
    data.qpos[0] = x
    mujoco.mju_euler2Quat(data.qpos[3:7], np.array([0.0, 0.0, yaw]), "xyz")
    counts: collections.Counter = collections.Counter()
    for step in range(3000):
        mujoco.mj_step(model, data)
        if step == 999:
            yaw0, xy0 = yaw_of(data), data.qpos[:2].copy()
        elif step > 999:
            counts[data.ncon] += 1
    return dict(sorted(counts.items())), yaw_of(data) - yaw0, data.qpos[:2] - xy0


def main() -> None:
    for mesh in (False, True):
        model = mujoco.MjModel.from_xml_string(model_xml(mesh))
        print("sole as a mesh (the convex collider)" if mesh
              else "sole as a box (the box-box collider, as the robot has it)")
        for x, yaw in POSES:
            counts, crept_yaw, crept_xy = rest(model, x, yaw)
            print(f"  centre {x:+.2f} m from the edge, yaw {yaw:.1f} rad: contacts per step "
                  f"{counts}; crept {crept_yaw:+.4f} rad, {1e3 * np.hypot(*crept_xy):.2f} mm")


if __name__ == "__main__":
    main()
