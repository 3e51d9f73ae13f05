"""Is a compiled path worth it? The leg IK with numba against today's numpy glue.

Issue #13 asks whether numba (or another compiled path) is worth its weight as a
dependency, with figures; the rule of the speed work is that a trial's metrics
stay bit for bit where the physics did not change. This measures both on one
representative part of the control cycle, the closed-form leg IK
(:func:`walking.robot.kinematics.solve_targets`, which every cycle runs on four
targets: both legs, the targets' and the plan's), compiled with numba as one loop
over the targets, the same operations in the same order, no fast-math:

- **NumPy's rounding of 3 x 3 products on this host.** The numpy glue's matrix
  products are NumPy's own SIMD loops and OpenBLAS's kernels, which use fused
  multiply-adds in an order of their own. For each kind of product (stacked or
  single; matrix or vector; the matrix contiguous or a transposed view) the share
  of random samples a recipe reproduces exactly: products added in order with
  fma, plain sums, or OpenBLAS's dgemv order;
- **bit for bit?** The compiled IK against ``solve_targets`` on random reachable
  targets (joint angles drawn within the limits, through the forward
  kinematics), with its 3 x 3 products rounded as NumPy rounds them and as plain
  sums: how many targets' angles are identical to the last bit;
- **BLAS from a kernel:** ``np.dot`` inside numba (SciPy's OpenBLAS) against
  NumPy's ``@`` at sizes 3 to 80, for the products whose order is not
  reproduced by hand;
- **the whole IK stage of a cycle,** :func:`walking.robot.ik.joint_targets_of`
  (the targets' and the plan's sets, one substep each: the waist's rotation, the
  feet in the waist frame, both legs, the joint vector), the shipped kernel
  (:mod:`walking.robot.ik_kernel`) against the numpy glue, on random waist and
  feet targets about the standing pose: how many cycles are identical to the last
  bit, and the time of one call each way;
- **how fast?** The median time of one call for 4 targets (a control cycle's) and
  for 64, each path;
- **what it costs:** numba's import time and the first call's compile time (per
  worker process, without numba's on-disk cache);
- **what a kernel cannot reproduce:** NumPy's own float64 transcendental
  functions (``np.arctan2``, ``np.arcsin``, ``np.exp``, ...) against libm's,
  which numba calls: the share of random arguments each gives bit for bit.

numba is an optional dependency of tmh: install it first (``pip install -e
".[compiled]"``; with llvmlite about 210 MB installed). Run from the repository
root (about 10 s):

    python benchmarks/compiled_ik.py [--samples 20000]

``docs/speed.md`` ("Is a compiled path worth it?", "The first compiled stage")
has the figures and what they mean for the issue's 25x.
"""

import argparse
import math
import statistics
import sys
import time
from functools import partial

import numpy as np

from walking.robot.description import load_description
from walking.robot.kinematics import kinematics, leg_fk, solve_targets


def kernels(numba):
    """The numba functions: the recipes of NumPy's 3 x 3 products and the IK of
    :func:`solve_targets` as one loop over the targets (``fused``: its 3 x 3
    products with NumPy's rounding on this host, else plain sums of products).
    They use the shipped kernel's fma and rotations
    (:mod:`walking.robot.ik_kernel`), whose IK stage :func:`compare_stage` measures."""
    from walking.robot.ik_kernel import _fma as fma
    from walking.robot.ik_kernel import _rotation as rot

    @numba.njit
    def product(A, B, fused):
        """A @ B of two 3 x 3 matrices: with ``fused`` the row's products added in
        order with one rounding each (fma), else plain sums."""
        C = np.zeros((3, 3))
        for i in range(3):
            for j in range(3):
                if fused:
                    C[i, j] = fma(A[i, 2], B[2, j], fma(A[i, 1], B[1, j], A[i, 0] * B[0, j]))
                else:
                    C[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]
        return C

    @numba.njit
    def recipes(A, B, v, C, y):
        """Per sample (n, 3): whether ``C`` is A @ B with fma in order, whether ``y``
        is A @ v as plain sums, whether it is A @ v as OpenBLAS's dgemv rounds it
        (fma(a2 v2, fma(a0 v0, a1 v1)))."""
        n = A.shape[0]
        out = np.zeros((n, 3), dtype=np.bool_)
        for k in range(n):
            out[k, 0] = np.all(product(A[k], B[k], True) == C[k])
            plain, blas = True, True
            for i in range(3):
                a0, a1, a2 = A[k, i, 0] * v[k, 0], A[k, i, 1] * v[k, 1], A[k, i, 2] * v[k, 2]
                plain = plain and a0 + a1 + a2 == y[k, i]
                fused = fma(A[k, i, 2], v[k, 2], fma(A[k, i, 0], v[k, 0], a1))
                blas = blas and fused == y[k, i]
            out[k, 1], out[k, 2] = plain, blas
        return out

    @numba.njit
    def solve(hips, signs, low, high, thigh, shank, ankles, feet, fused):
        n = ankles.shape[0]
        q = np.zeros((n, 6))
        clipped = np.zeros(n, dtype=np.bool_)
        reachable = np.zeros(n, dtype=np.bool_)
        for k in range(n):
            R_f = feet[k]
            d0, d1, d2 = (hips[k, 0] - ankles[k, 0], hips[k, 1] - ankles[k, 1],
                          hips[k, 2] - ankles[k, 2])
            # the hip in the foot frame: a stacked matrix-vector product (plain sums)
            x = R_f[0, 0] * d0 + R_f[1, 0] * d1 + R_f[2, 0] * d2
            y = R_f[0, 1] * d0 + R_f[1, 1] * d1 + R_f[2, 1] * d2
            z = R_f[0, 2] * d0 + R_f[1, 2] * d1 + R_f[2, 2] * d2
            t, s = thigh[k], shank[k]
            cos_knee = (x * x + y * y + z * z - t * t - s * s) / (2.0 * t * s)
            ok = -1.0 <= cos_knee <= 1.0
            q4 = math.acos(min(max(cos_knee, -1.0), 1.0))
            vx, vz = -t * math.sin(q4), s + t * math.cos(q4)
            sin_roll = y / vz
            reachable[k] = ok and abs(sin_roll) <= 1.0
            q5 = math.asin(min(max(sin_roll, -1.0), 1.0))
            q6 = math.atan2(vx, vz * math.cos(q5)) - math.atan2(x, z)
            R = product(product(product(R_f, rot(1, -q6), fused), rot(0, -q5), fused),
                        rot(1, -q4), fused)
            row = (math.atan2(R[0, 2], R[2, 2]), math.asin(min(max(-R[1, 2], -1.0), 1.0)),
                   math.atan2(R[1, 0], R[1, 1]), q4, q5, q6)
            for j in range(6):
                a = ((row[j] + math.pi) % (2.0 * math.pi) - math.pi) * signs[k, j]
                b = min(max(a, low[k, j]), high[k, j])
                clipped[k] = clipped[k] or b != a
                q[k, j] = b
        return q, clipped, reachable

    @numba.njit
    def in_order(a, b, fused):
        """The products a_i b_i of two vectors of one length (a row of a matrix
        against a column) added in order: each with one rounding (fma), or plain."""
        c = a[0] * b[0]
        for i in range(1, a.size):
            c = fma(a[i], b[i], c) if fused else c + a[i] * b[i]
        return c

    @numba.njit
    def others(a, b, A, B, C, dots, sums):
        """Per sample (n, 3): whether ``dots`` is a @ b as plain sums in order,
        ``sums`` a's sum in order, and ``C`` (k, m) A @ B with fma in order."""
        n = a.shape[0]
        out = np.zeros((n, 3), dtype=np.bool_)
        for k in range(n):
            out[k, 0] = in_order(a[k], b[k], False) == dots[k]
            total = a[k, 0]
            for i in range(1, a.shape[1]):
                total = total + a[k, i]
            out[k, 1] = total == sums[k]
            ok = True
            for i in range(A.shape[1]):
                for j in range(B.shape[2]):
                    ok = ok and in_order(A[k, i], B[k, :, j].copy(), True) == C[k, i, j]
            out[k, 2] = ok
        return out

    @numba.njit
    def blas(A, x, B):
        """``np.dot`` inside a kernel (numba calls SciPy's BLAS): A @ x and A @ B."""
        return np.dot(A, x), np.dot(A, B)

    return recipes, solve, others, blas


def leg_arrays(legs) -> tuple[np.ndarray, ...]:
    """The kernels' per-target leg arrays: hips (n, 3), signs, lower and upper
    limits (n, 6), thigh and shank lengths (n,) of ``legs[k]`` for target k."""
    return tuple(np.array([getattr(g, f) for g in legs])
                 for f in ("hip", "signs", "lower", "upper", "thigh", "shank"))


def targets(legs, n: int, rng: np.random.Generator):
    """``n`` reachable targets, the legs alternating: (each target's leg, ankles
    (n, 3), feet (n, 3, 3))."""
    chosen, ankles, feet = [], [], []
    for k in range(n):
        g = legs[k % 2]
        q = rng.uniform(0.8 * g.lower, 0.8 * g.upper)  # chain order
        ankle, R = leg_fk(g, q)
        chosen.append(g)
        ankles.append(ankle)
        feet.append(R)
    return chosen, np.array(ankles), np.array(feet)


def compare_stage(legs, samples: int) -> None:
    """The whole IK stage of a cycle, the targets' and the plan's set of one
    substep each: the shipped kernel (:func:`walking.robot.ik_kernel.joint_targets_kernel`,
    one call a set) against the numpy glue
    (:func:`walking.robot.ik.numpy_joint_targets_of`), on random waist and feet
    targets about the standing pose."""
    from walking.robot.command import PoseTargets
    from walking.robot.ik import numpy_joint_targets_of
    from walking.robot.ik_kernel import joint_targets_kernel
    from walking.robot.kernel_ops import leg_table
    from walking.robot.kinematics import standing_pose

    kin = kinematics(load_description())
    stand = standing_pose(kin)
    feet = np.array([leg_fk(g, stand[g.indices])[0] for g in legs])  # waist frame
    rng = np.random.default_rng(4)
    table, indices = leg_table(legs)

    def case():
        sets = []
        for _ in range(2):
            yaw = rng.uniform(-np.pi, np.pi)
            waist = rng.uniform(-1.0, 1.0, 3)
            c, s = np.cos(yaw), np.sin(yaw)
            R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            ankles = waist + (feet + rng.uniform(-0.04, 0.04, (2, 3))) @ R.T
            targets = PoseTargets(np.zeros(1), waist[None], np.array([yaw]), ankles[None],
                                  (yaw + rng.uniform(-0.3, 0.3, 2))[None], ankles[None],
                                  np.zeros((1, 2)), np.zeros(1, dtype=bool),
                                  np.zeros(1, dtype=int))
            sets.append((targets, tuple(rng.uniform(-0.1, 0.1, 2))))
        return sets

    def compiled(sets):
        return [joint_targets_kernel(t.waist, t.waist_yaw, t.ankles, t.foot_yaws, roll, pitch,
                                     stand, table, indices) for t, (roll, pitch) in sets]

    same = 0
    for _ in range(samples // 10):
        sets = case()
        same += all(np.array_equal(q, q_c) and exact == exact_c
                    for (q, exact), (q_c, exact_c) in zip(
                        numpy_joint_targets_of(kin, sets, stand), compiled(sets), strict=True))
    sets = case()
    glue = per_call_us(partial(numpy_joint_targets_of, kin, sets, stand), 4000)
    loop = per_call_us(partial(compiled, sets), 4000)
    print(f"the cycle's whole IK stage (walking.robot.ik.joint_targets_of, two sets of one "
          f"substep): {same} of {samples // 10} random cycles bit for bit; numpy glue "
          f"{glue:.1f} us, the shipped kernel {loop:.1f} us ({glue / loop:.0f}x)")


#: NumPy's functions the control cycle calls, with libm's (Python's ``math``, which
#: numba calls too) and the samples' range.
TRANSCENDENTALS = (
    ("sin", np.sin, math.sin, (-4.0, 4.0)), ("cos", np.cos, math.cos, (-4.0, 4.0)),
    ("sqrt", np.sqrt, math.sqrt, (0.0, 10.0)), ("arcsin", np.arcsin, math.asin, (-1.0, 1.0)),
    ("arccos", np.arccos, math.acos, (-1.0, 1.0)), ("arctan2", np.arctan2, math.atan2, None),
    ("exp", np.exp, math.exp, (-5.0, 5.0)), ("tanh", np.tanh, math.tanh, (-3.0, 3.0)),
)


def numpy_against_libm(samples: int) -> None:
    """The share of random arguments on which NumPy's float64 function gives libm's
    result to the last bit, on arrays of ``samples`` and on NumPy scalars: where
    NumPy runs SIMD code of its own (AVX-512), a compiled kernel cannot give its
    results, and the numpy call must stay (or the kernel be split around it)."""
    rng = np.random.default_rng(5)
    print("NumPy's float64 functions against libm's (math.*, what numba calls), the share "
          f"of {samples} random arguments bit for bit (an array / NumPy scalars):")
    for name, ours, libm, span in TRANSCENDENTALS:
        args = ((rng.normal(size=samples), rng.normal(size=samples)) if span is None
                else (rng.uniform(*span, samples),))
        expected = np.array([libm(*a) for a in zip(*args, strict=True)])
        array = np.mean(ours(*args) == expected)
        n = min(samples, 5000)
        scalar = np.mean([float(ours(*(np.float64(a[i]) for a in args))) == expected[i]
                          for i in range(n)])
        print(f"  {name:<8} {100 * array:6.2f} / {100 * scalar:6.2f} %")


def per_call_us(call, repeats: int) -> float:
    """The median time of one call [us] over ``repeats`` calls, in batches of 50."""
    times = []
    for _ in range(max(1, repeats // 50)):
        start = time.perf_counter()
        for _ in range(50):
            call()
        times.append((time.perf_counter() - start) / 50)
    return 1e6 * statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20000, help="targets compared")
    args = parser.parse_args()
    start = time.perf_counter()
    try:
        import numba
    except ImportError:
        print("numba is not installed: pip install numba", file=sys.stderr)
        return 2
    imported = time.perf_counter() - start
    legs = kinematics(load_description()).legs
    recipes, solve, others, blas = kernels(numba)

    chosen, ankles, feet = targets(legs, 4, np.random.default_rng(0))
    start = time.perf_counter()
    solve(*leg_arrays(chosen), ankles, feet, True)
    compile_s = time.perf_counter() - start
    print(f"numba {numba.__version__}, numpy {np.__version__}; import numba "
          f"{1e3 * imported:.0f} ms, the IK's first call (compile) {compile_s:.2f} s, "
          "per worker process")

    rng = np.random.default_rng(3)
    A, B, v = (rng.normal(size=(args.samples, 3, 3)), rng.normal(size=(args.samples, 3, 3)),
               rng.normal(size=(args.samples, 3)))
    At = np.swapaxes(A, 1, 2)  # a transposed view, as the IK's R_f.T
    cases = (("stacked (np.matmul on (n, 3, 3))", A, np.matmul(A, B),
              np.matmul(A, v[..., None])[..., 0]),
             ("stacked, the first a transposed view", np.ascontiguousarray(At),
              np.matmul(At, B), np.matmul(At, v[..., None])[..., 0]),
             ("single (3, 3) @ (3, 3) and (3, 3) @ (3,)", A,
              np.array([a @ b for a, b in zip(A, B, strict=True)]),
              np.array([a @ x for a, x in zip(A, v, strict=True)])))
    print(f"NumPy's 3 x 3 products on this host, the share of {args.samples} random "
          "samples each recipe reproduces bit for bit (A @ B: fma in order; A @ v: plain "
          "sums / OpenBLAS's dgemv order):")
    for name, left, C, y in cases:
        share = 100 * recipes(left, B, v, C, y).mean(axis=0)
        print(f"  {name:<42} A @ B {share[0]:6.2f} %   A @ v {share[1]:6.2f} / "
              f"{share[2]:6.2f} %")

    print("other small reductions (a @ b of two vectors: plain sums in order; a.sum(): "
          "in order; a (5, k) @ (k, 2) product: fma in order):")
    for k in (3, 6, 9):
        a, b = rng.normal(size=(args.samples, k)), rng.normal(size=(args.samples, k))
        A, B = rng.normal(size=(args.samples, 5, k)), rng.normal(size=(args.samples, k, 2))
        share = 100 * others(a, b, A, B, np.array([x @ y for x, y in zip(A, B, strict=True)]),
                             np.array([x @ y for x, y in zip(a, b, strict=True)]),
                             a.sum(axis=1)).mean(axis=0)
        print(f"  length {k}: a @ b {share[0]:6.2f} %   a.sum() {share[1]:6.2f} %   "
              f"(5, {k}) @ ({k}, 2) {share[2]:6.2f} %")

    print("BLAS called from a kernel (np.dot in numba, SciPy's OpenBLAS) against NumPy's @, "
          "square A (n, n), x (n,), B (n, 4):")
    for n in (3, 6, 20, 80):
        count = max(args.samples // 100, 10)
        same = np.zeros(2)
        for _ in range(count):
            A, x, B = rng.normal(size=(n, n)), rng.normal(size=n), rng.normal(size=(n, 4))
            Ax, AB = blas(A, x, B)
            same += (np.array_equal(Ax, A @ x), np.array_equal(AB, A @ B))
        print(f"  n = {n:2d}: A @ x {100 * same[0] / count:6.2f} %   A @ B "
              f"{100 * same[1] / count:6.2f} % of {count}")

    chosen, ankles, feet = targets(legs, args.samples, np.random.default_rng(1))
    ours = solve_targets(chosen, ankles, feet)
    print(f"the leg IK (walking.robot.kinematics.solve_targets) on {args.samples} "
          "reachable targets, numba against numpy:")
    for fused in (True, False):
        theirs = solve(*leg_arrays(chosen), ankles, feet, fused)
        equal = ours[0] == theirs[0]
        flags = np.array_equal(ours[1], theirs[1]) and np.array_equal(ours[2], theirs[2])
        print(f"  3 x 3 products {'as NumPy rounds them' if fused else 'as plain sums':<22}"
              f" {equal.all(axis=1).sum():6d} targets bit for bit "
              f"({100 * equal.mean():.2f} % of the angles), largest difference "
              f"{np.abs(ours[0] - theirs[0]).max():.2g} rad; flags "
              f"{'the same' if flags else 'differ'}")
    compare_stage(legs, args.samples)
    numpy_against_libm(args.samples)
    for n in (4, 64):
        chosen, ankles, feet = targets(legs, n, np.random.default_rng(2))
        prepared = leg_arrays(chosen)
        glue = per_call_us(partial(solve_targets, chosen, ankles, feet), 4000)
        loop = per_call_us(partial(solve, *prepared, ankles, feet, True), 4000)
        print(f"  {n:3d} targets a call: numpy glue {glue:7.1f} us, numba {loop:6.1f} us "
              f"({glue / loop:.0f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
