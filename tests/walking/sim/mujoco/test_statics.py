"""The standing robot's force-difference stiffness, measured in MuJoCo."""

from walking.robot.description import load_description
from walking.sim.mujoco.statics import force_difference_stiffness


def test_comans_force_difference_stiffness_is_tens_of_kilonewtons_per_metre():
    k = force_difference_stiffness(load_description())
    # the two legs in series with the contact: stiff, but far from rigid
    assert 1e4 < k < 2e5
    assert force_difference_stiffness(load_description()) == k  # cached, the same robot

