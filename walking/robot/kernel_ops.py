"""The small products of the compiled stages, rounded as NumPy rounds them here.

A compiled stage (:mod:`walking.robot.ik_kernel`, :mod:`walking.robot.measure_kernel`)
gives its numpy path's results to the last bit only if each small product adds
its terms in NumPy's order and rounds as NumPy does. On this host class (x86-64
with FMA, AVX-512; NumPy's matmul and OpenBLAS; ``docs/speed.md``, "Is a compiled
path worth it?"):

- a matrix product of 3-column factors (single, stacked, either factor a
  transposed view) adds each row's three products in order with fused
  multiply-adds (:func:`product`);
- a contiguous 3 x 3 matrix times a vector follows OpenBLAS's dgemv,
  ``fma(a2 v2, fma(a0 v0, a1 v1))`` (:func:`matvec`); a vector times a transposed
  matrix, ``v @ M.T``, is that matrix times the vector;
- a transposed view times a vector, and a short dot product, are plain sums in order.

Those orders are run-time choices of NumPy and OpenBLAS on this CPU, not a
promise: each stage is checked against its numpy path before it is used
(:mod:`walking.robot.compiled`). No fast-math anywhere.
"""

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` rounded once (LLVM's ``llvm.fma.f64``: the CPU's instruction,
    or a correctly rounded fallback where it has none)."""
    def codegen(context, builder, signature, args):
        double = args[0].type
        f = builder.module.declare_intrinsic(
            "llvm.fma", [double], ir.FunctionType(double, [double] * 3))
        return builder.call(f, args)
    return types.float64(types.float64, types.float64, types.float64), codegen


@njit(cache=True)
def product(A, B):
    """A @ B of two 3 x 3 matrices as NumPy rounds it here: each row's products
    added in order with one rounding each (fma)."""
    C = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            C[i, j] = fma(A[i, 2], B[2, j], fma(A[i, 1], B[1, j], A[i, 0] * B[0, j]))
    return C


@njit(cache=True)
def matvec(A, v):
    """A @ v of a contiguous 3 x 3 matrix and a vector (3,) as OpenBLAS's dgemv
    rounds it here: ``fma(a2 v2, fma(a0 v0, a1 v1))`` per row."""
    out = np.empty(3)
    for i in range(3):
        out[i] = fma(A[i, 2], v[2], fma(A[i, 0], v[0], A[i, 1] * v[1]))
    return out


@njit(cache=True)
def row_times_transposed(d, M):
    """``d @ M.T`` of one row ``d`` (3,) of a matrix product (each row's products
    added in order with fma)."""
    out = np.empty(3)
    for j in range(3):
        out[j] = fma(d[2], M[j, 2], fma(d[1], M[j, 1], d[0] * M[j, 0]))
    return out


@njit(cache=True)
def point_to_plan(d, target, turn):
    """``target + d @ turn.T`` of one point's offset ``d`` (3,) from the anchor
    (:meth:`walking.robot.frames.PlanFrame.point` of one point: a matrix-vector
    product)."""
    turned = matvec(turn, d)
    out = np.empty(3)
    for j in range(3):
        out[j] = target[j] + turned[j]
    return out


@njit(cache=True)
def rotation(axis, a):
    """``walking.robot.rotations.rot_x`` (0), ``rot_y`` (1) or ``rot_z`` (2) of ``a`` [rad]."""
    c, s = math.cos(a), math.sin(a)
    R = np.zeros((3, 3))
    if axis == 0:
        R[0, 0], R[1, 1], R[2, 2], R[1, 2], R[2, 1] = 1.0, c, c, -s, s
    elif axis == 1:
        R[1, 1], R[0, 0], R[2, 2], R[2, 0], R[0, 2] = 1.0, c, c, -s, s
    else:
        R[2, 2], R[0, 0], R[1, 1], R[0, 1], R[1, 0] = 1.0, c, c, -s, s
    return R


@njit(cache=True)
def quat_to_matrix(q):
    """:func:`walking.robot.rotations.quat_to_matrix`: normalised by its norm (a dot
    product with itself, plain sums in order), then the entries on floats."""
    norm = math.sqrt(((q[0] * q[0] + q[1] * q[1]) + q[2] * q[2]) + q[3] * q[3])
    w, x, y, z = q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    return R


@njit(cache=True)
def matrix_to_quat(M):
    """:func:`walking.robot.rotations.matrix_to_quat`, the same branches and order."""
    t = (M[0, 0] + M[1, 1]) + M[2, 2]
    q = np.empty(4)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q[0], q[1] = 0.25 * s, (M[2, 1] - M[1, 2]) / s
        q[2], q[3] = (M[0, 2] - M[2, 0]) / s, (M[1, 0] - M[0, 1]) / s
    else:
        i = 0  # np.argmax: the first largest
        if M[1, 1] > M[i, i]:
            i = 1
        if M[2, 2] > M[i, i]:
            i = 2
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(((1.0 + M[i, i]) - M[j, j]) - M[k, k])
        q[0] = (M[k, j] - M[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (M[j, i] + M[i, j]) / s
        q[1 + k] = (M[k, i] + M[i, k]) / s
    norm = math.sqrt(((q[0] * q[0] + q[1] * q[1]) + q[2] * q[2]) + q[3] * q[3])
    for r in range(4):
        q[r] /= norm
    if not q[0] >= 0:
        for r in range(4):
            q[r] = -q[r]
    return q


#: The columns of :func:`leg_table`'s rows: the hip centre (3) [m], the joints'
#: signs (6), their lower and upper limits (6 each) [rad], thigh, shank and ankle
#: to F/T site [m].
HIP, SIGNS, LOWER, UPPER = slice(0, 3), slice(3, 9), slice(9, 15), slice(15, 21)
THIGH, SHANK, ANKLE_TO_FT = 21, 22, 23


def leg_table(legs) -> tuple[np.ndarray, np.ndarray]:
    """The kernels' arrays of (left, right) :class:`~walking.robot.kinematics.LegGeometry`:
    one row of figures per leg (2, 24) (columns: :data:`HIP` ...) and the joints'
    places in the joint vector (2, 6)."""
    table = np.array([[*g.hip, *g.signs, *g.lower, *g.upper, g.thigh, g.shank, g.ankle_to_ft]
                      for g in legs], dtype=float)
    return table, np.array([g.indices for g in legs], dtype=np.int64)
