"""What the plan's grid cache costs a controller per cycle, with a touchdown's replan
resampling the changed phases in place against cutting the cache and regrowing it.

    python benchmarks/plan_cache.py [--rounds 5] [--steps 75]

The walk is walk_forward's plan (0.1 m steps of 0.24 s single and 0.16 s double
support, COMAN's hip half-width) on the 20 ms grid, with one derived row (as the
framework caches the legs' known part). Every cycle samples the horizon's window
(one sample before now to 81 after, as ``WalkingFramework.step``); at each
touchdown the landed footstep moves 3 mm (the measured landing, as
``WalkingFramework._move_landed``). "cut" is the same walk with
``GaitPlan._changed_phases`` answering None, which cuts the cache three steps back
and regrows it (the code before 2026-12-25's fourteenth session, but for its
per-phase ``_sample``). Each round runs both, alternated; it prints the CPU-time
medians per cycle, their ratio, and the rows sampled per touchdown, and checks
that both walks saw the same windows.
"""

import harness  # noqa: F401  (pins NumPy's and OpenBLAS's kernels, as tmh does, before NumPy)

# isort: split

import argparse
import statistics
import time

import numpy as np

from walking.planning.footsteps import Footstep, plan_straight_footsteps
from walking.planning.gait import FootGeometry, GaitPlan
from walking.state_machine import PhaseTimings, WalkState

DT = 0.02
WINDOW = DT * np.arange(-1, 82)


def _walk(steps: int, cut: bool) -> tuple[float, int, list[int], bytes]:
    """One walk: CPU time [s], cycles, rows sampled per touchdown, the windows' hash."""
    timings = PhaseTimings(initialize_s=1.0, single_support_s=0.24, double_support_s=0.16)
    plan = GaitPlan(plan_straight_footsteps(steps, 0.1, 0.0726), timings, FootGeometry(),
                    0.5, t_start=0.5)
    plan.cache_on_grid(DT)
    plan.add_derived("twice_hip", lambda sample: 2.0 * sample.hip)
    if cut:
        plan._changed_phases = lambda present, first: None
    sampled, rows = [], 0
    original = plan._sample

    def counting(times, feet_only=False):
        nonlocal rows
        rows += times.size
        return original(times, feet_only)

    plan._sample = counting
    digest, landed, cycles = 0, -1, int(plan.end_time / DT)
    start = time.process_time()
    for k in range(1, cycles):
        now = k * DT
        phase = plan.phase_at(now)
        if phase.state is WalkState.DOUBLE_SUPPORT and phase.step >= 0 and phase.step != landed:
            landed, rows = phase.step, 0
            i = phase.step + 2
            f = plan.footsteps[i]
            plan.replace_footsteps(i, [Footstep(f.x + 0.003, f.y - 0.002, f.yaw, f.side),
                                       *plan.footsteps[i + 1:]])
        window, (hips,) = plan.window(now + WINDOW, "twice_hip")
        if landed == phase.step and k > 1 and plan.phase_at(now - DT).state is not phase.state:
            sampled.append(rows)  # the touchdown's cycle: its replan and its window
        digest = hash((digest, window.feet.tobytes(), hips.tobytes()))
    return time.process_time() - start, cycles - 1, sampled, digest


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=75)
    args = parser.parse_args()
    _walk(args.steps, False)  # warm-up: imports and first calls
    times = {False: [], True: []}
    sampled, digests = {}, {}
    for r in range(args.rounds):
        for cut in ((False, True) if r % 2 == 0 else (True, False)):
            cpu, cycles, rows, digest = _walk(args.steps, cut)
            times[cut].append(cpu / cycles)
            sampled[cut], digests[cut] = rows, digest
    in_place, cut = (statistics.median(times[c]) * 1e6 for c in (False, True))
    print(f"{args.steps} steps, {cycles} cycles, {args.rounds} rounds alternated (CPU time)")
    for name, us, c in (("resampled in place", in_place, False), ("cut and regrown", cut, True)):
        print(f"  {name:20s} {us:7.1f} us a cycle, "
              f"{statistics.median(sampled[c]):.0f} rows sampled a touchdown")
    print(f"  ratio {in_place / cut:.2f}; the same windows: {digests[False] == digests[True]}")


if __name__ == "__main__":
    main()
