"""The compiled stages' small products: rounded once per term where they use fma,
and NumPy's to the last bit where this machine's stages run compiled."""

import numpy as np
import pytest

pytest.importorskip("numba")

from numba import njit  # noqa: E402

from walking.robot.description import load_description  # noqa: E402
from walking.robot.ik import ik_path  # noqa: E402
from walking.robot.kernel_ops import fma, matvec, point_to_plan, product, rotation  # noqa: E402
from walking.robot.kinematics import kinematics  # noqa: E402
from walking.robot.rotations import rot_x, rot_y, rot_z  # noqa: E402

KIN = kinematics(load_description())  # COMAN


@njit
def _fma(a, b, c):
    return fma(a, b, c)  # an intrinsic: callable from compiled code only


def test_fma_rounds_once():
    a, b = 1.0 + 2.0**-30, 1.0 - 2.0**-30
    assert a * b - 1.0 == 0.0  # the product alone rounds the difference away
    assert _fma(a, b, -1.0) == -(2.0**-60)


def test_rotations_are_the_numpy_ones_entry_for_entry():
    for a in np.random.default_rng(0).uniform(-4.0, 4.0, 50):
        for axis, numpy_rotation in enumerate((rot_x, rot_y, rot_z)):
            assert rotation(axis, a).tobytes() == numpy_rotation(a).tobytes()


def test_products_are_numpys_within_rounding_and_to_the_bit_where_stages_run():
    rng = np.random.default_rng(1)
    bitwise = ik_path(KIN) == "compiled"  # this machine's recipe is NumPy's
    for _ in range(2000):
        A, B, v, target = (rng.normal(size=(3, 3)), rng.normal(size=(3, 3)),
                           rng.normal(size=3), rng.normal(size=3))
        for got, want in ((product(A, B), A @ B), (matvec(A, v), A @ v),
                          (point_to_plan(v, target, A), target + v @ A.T)):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-14)
            if bitwise:
                assert got.tobytes() == want.tobytes()
