"""The gait plan's fast paths give bit for bit what the plain computations give.

Each reference here is the straightforward computation the plan used before it
was made fast (one phase at a time through boolean masks, the swing and hip
functions called per phase, the pair box by testing every bisection step).
"""

import numpy as np
import pytest

from walking.planar import wrap
from walking.planning.footsteps import Footstep, Side, plan_footsteps_from_commands
from walking.planning.gait import FootGeometry, GaitPlan, GaitSample, Phase, side_index
from walking.planning.hip_reference import lipm_hip_segment
from walking.planning.support import convex_hull, distance_outside, foot_corners
from walking.planning.swing import smoothstep, swing_trajectory
from walking.state_machine import PhaseTimings, WalkState


def _turning_plan(turn=0.1, lateral=0.03, n=6):
    left = Footstep(0.0, 0.0726, 0.0, Side.LEFT)
    right = Footstep(0.0, -0.0726, 0.0, Side.RIGHT)
    commands = np.array([[0.05, lateral, turn]] * n)
    steps = plan_footsteps_from_commands(left, right, commands, 0.0726)
    return GaitPlan(steps, PhaseTimings(0.4, 0.24, 0.16), FootGeometry(0.2, 0.1, 0.9, 0.04),
                    0.509, t_start=0.2)


def _reference_sample(plan: GaitPlan, times: np.ndarray) -> GaitSample:
    N = times.size
    out = {name: np.zeros(shape) for name, shape in (
        ("state", N), ("step", N), ("stance_side", N), ("zmp", (N, 2)),
        ("zmp_lower", (N, 2)), ("zmp_upper", (N, 2)), ("hip", (N, 2)),
        ("feet", (N, 2, 3)), ("foot_yaws", (N, 2)))}
    index = np.clip(np.searchsorted(plan.phase_starts, times + 1e-9, "right") - 1, 0, None)
    for k in np.unique(index):
        phase, sel = plan.phases[k], index == k
        t = times[sel]
        lam = np.clip((t - phase.t_start) / phase.duration, 0.0, 1.0)[:, None]
        out["state"][sel] = phase.state
        out["step"][sel] = phase.step
        out["stance_side"][sel] = side_index(phase.stance.side)
        out["zmp"][sel] = (1 - lam) * phase.zmp_from + lam * phase.zmp_to
        box = (1 - lam[:, :, None]) * phase.box_from + lam[:, :, None] * phase.box_to
        out["zmp_lower"][sel], out["zmp_upper"][sel] = box[:, 0], box[:, 1]
        if phase.state in (WalkState.SINGLE_SUPPORT, WalkState.DOUBLE_SUPPORT):
            if phase.state is WalkState.SINGLE_SUPPORT:
                t0, lift_off = phase.t_start, phase.other
            else:
                t0 = phase.t_start - plan.timings.single_support_s
                lift_off = next(p.other for p in plan.phases if p.step == phase.step
                                and p.state is WalkState.SINGLE_SUPPORT)
            stance = phase.stance.position
            out["hip"][sel] = lipm_hip_segment(
                t, t0, t0 + plan.timings.step_s, stance, 0.5 * (stance + lift_off.position),
                0.5 * (stance + phase.landing.position), plan.omega)
        else:
            out["hip"][sel] = 0.5 * (phase.stance.position + phase.other.position)
        stance, moving = side_index(phase.stance.side), side_index(phase.other.side)
        out["feet"][sel, stance, :2] = phase.stance.position
        out["foot_yaws"][sel, stance] = phase.stance.yaw
        if phase.state is WalkState.SINGLE_SUPPORT:
            out["feet"][sel, moving] = swing_trajectory(
                phase.other.position, phase.landing.position, plan.foot.swing_height, lam[:, 0])
            turn = float(wrap(phase.landing.yaw - phase.other.yaw))
            out["foot_yaws"][sel, moving] = phase.other.yaw + smoothstep(lam[:, 0]) * turn
        else:
            out["feet"][sel, moving, :2] = phase.other.position
            out["foot_yaws"][sel, moving] = phase.other.yaw
    leg_masses = 0.5 * (out["feet"][:, :, :2] + out["hip"][:, None, :])
    return GaitSample(times=times, leg_masses=leg_masses,
                      **{k: (v.astype(int) if k in ("state", "step", "stance_side") else v)
                         for k, v in out.items()})


def _reference_pair_box(plan: GaitPlan, a: Footstep, b: Footstep) -> np.ndarray:
    boxes = np.stack([plan._box(a), plan._box(b)])
    box = np.array([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])
    f = plan.foot
    hull = convex_hull(np.vstack([foot_corners(ft, f.length, f.width, f.zmp_scale)
                                  for ft in (a, b)]))
    center, half = box.mean(axis=0), 0.5 * (box[1] - box[0])

    def inside(t: float) -> bool:
        corners = center + t * half * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]])
        return all(distance_outside(c, hull) <= 1e-12 for c in corners)

    if inside(1.0):
        return box
    low, high = 0.0, 1.0
    for _ in range(30):
        low, high = (((low + high) / 2, high) if inside((low + high) / 2)
                     else (low, (low + high) / 2))
    return np.array([center - low * half, center + low * half])


def _same(a: GaitSample, b: GaitSample) -> None:
    for name in GaitSample.__dataclass_fields__:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name


@pytest.mark.parametrize("turn", [0.0, 0.1, -0.3])
def test_samples_equal_the_plain_computation_bit_for_bit(turn):
    plan = _turning_plan(turn)
    rng = np.random.default_rng(0)
    end = plan.end_time + 0.5
    for times in (np.linspace(0.0, end, 777), 0.013 + 0.004 * np.arange(5),
                  rng.uniform(0.0, end, 50), np.array([plan.phases[3].t_start]),
                  np.array([]), np.sort(rng.uniform(0.0, end, 9))):
        _same(plan.sample(times), _reference_sample(plan, times))


def test_grid_windows_are_read_only_views_equal_to_samples():
    plan = _turning_plan(0.1)
    plan.cache_on_grid(0.02)
    plan.add_derived("double_hip", lambda sample: 2.0 * sample.hip)
    for start in (1.0, 3.3, 0.0):
        times = 0.02 * np.arange(-1, 82) + start
        (window, (hips,)), copy = plan.window(times, "double_hip"), plan.sample(times)
        _same(window, copy)
        assert hips.tobytes() == (2.0 * copy.hip).tobytes()
        assert copy.hip.flags.writeable
        if start > 0:  # at 0 the window starts before the grid: computed
            assert not window.hip.flags.writeable
            with pytest.raises(ValueError):
                window.feet[0, 0, 0] = 1.0
    off, (hips,) = plan.window(np.array([1.001, 2.0]), "double_hip")  # computed
    _same(off, _reference_sample(plan, np.array([1.001, 2.0])))
    plan.replace_footsteps(5, plan.footsteps[5:])  # the same footsteps: nothing changes
    _same(plan.window(times, "double_hip")[0], _reference_sample(plan, 0.02 * np.arange(
        -1, 82)))


@pytest.mark.parametrize("index", [2, 4, 7])
def test_a_moved_footstep_resamples_the_cached_rows_of_the_phases_it_changes(index):
    plan = _turning_plan(0.1)
    plan.cache_on_grid(0.02)
    plan.add_derived("double_hip", lambda sample: 2.0 * sample.hip)
    times = 0.02 * np.arange(0, int(plan.end_time / 0.02) + 20)
    before, (hips_before,) = plan.window(times, "double_hip")  # caches every row
    held = {name: getattr(before, name).copy() for name in GaitSample.__dataclass_fields__}
    cached = plan._cache.times.size
    f = plan.footsteps[index]
    plan.replace_footsteps(index, [Footstep(f.x + 0.013, f.y - 0.007, f.yaw, f.side),
                                   *plan.footsteps[index + 1:]])
    assert plan._cache.times.size == cached  # resampled in place, not cut and regrown
    fresh = GaitPlan(plan.footsteps, plan.timings, plan.foot, 0.509, t_start=0.2)
    after, (hips,) = plan.window(times, "double_hip")
    _same(after, _reference_sample(fresh, times))
    assert hips.tobytes() == (2.0 * fresh.sample(times).hip).tobytes()
    moved = ~np.all(after.feet == held["feet"], axis=(1, 2))
    assert 0 < moved.sum() < times.size  # some rows changed, the others were kept
    for name, values in held.items():  # the views handed out before are as they were
        assert getattr(before, name).tobytes() == values.tobytes(), name
    assert hips_before.tobytes() == (2.0 * held["hip"]).tobytes()


def _pairs():
    rng = np.random.default_rng(1)
    for _ in range(300):
        x, y, yaw = rng.uniform(-0.3, 0.3), rng.uniform(0.05, 0.25), rng.uniform(-1.5, 1.5)
        a = Footstep(0.0, 0.0, rng.uniform(-0.6, 0.6), Side.LEFT)
        yield a, Footstep(x, -y, yaw, Side.RIGHT)
    yield Footstep(0.0, 0.1, 0.0, Side.LEFT), Footstep(0.0, -0.1, 0.0, Side.RIGHT)
    yield Footstep(0.0, 0.0, 0.0, Side.LEFT), Footstep(0.0, 0.0, 0.0, Side.RIGHT)


def test_pair_boxes_equal_the_plain_bisection_bit_for_bit():
    plan = _turning_plan()
    shrunk = 0
    for a, b in _pairs():
        fast, plain = plan._pair_box(a, b), _reference_pair_box(plan, a, b)
        assert fast.tobytes() == plain.tobytes()
        boxes = np.stack([plan._box(a), plan._box(b)])
        bounding = np.array([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])
        shrunk += not np.array_equal(plain, bounding)
    assert shrunk > 100  # most pairs go through the bisection


@pytest.mark.parametrize("grid", [False, True])
def test_phase_lookups_and_zmp_boxes_in_turned_frames_are_unchanged(grid):
    plan = _turning_plan(0.2)
    times = np.linspace(-0.1, plan.end_time + 1.0, 501)
    if grid:
        plan.cache_on_grid(0.02)
        times = 0.02 * np.arange(0, int(plan.end_time / 0.02) + 50)
    index = np.clip(np.searchsorted(plan.phase_starts, times + 1e-9, "right") - 1, 0, None)
    assert [plan.phase_at(t) for t in times] == [plan.phases[k] for k in index]
    for yaw in (0.0, 0.37, -1.2):
        lower, upper = plan.zmp_boxes(times, yaw)
        expected_lower, expected_upper = np.zeros_like(lower), np.zeros_like(upper)
        for k in np.unique(index):
            phase, sel = plan.phases[k], index == k
            lam = np.clip((times[sel] - phase.t_start) / phase.duration, 0.0, 1.0)[:, None]
            boxes = []
            for feet in phase.box_feet:
                c, s = np.cos(yaw), np.sin(yaw)
                turned = [Footstep(c * f.x + s * f.y, -s * f.x + c * f.y, f.yaw - yaw, f.side)
                          for f in feet]
                boxes.append(plan._box(turned[0]) if len(turned) == 1
                             else _reference_pair_box(plan, *turned))
            box = (1 - lam[:, :, None]) * boxes[0] + lam[:, :, None] * boxes[1]
            expected_lower[sel], expected_upper[sel] = box[:, 0], box[:, 1]
        assert lower.tobytes() == expected_lower.tobytes()
        assert upper.tobytes() == expected_upper.tobytes()
    for footstep in (2, 4, 5):
        feet, zmp = plan.shift_response(times, footstep)
        expected_feet, expected_zmp = np.zeros_like(feet), np.zeros_like(zmp)
        for k in np.unique(index):
            phase, sel = plan.phases[k], index == k
            lam = np.clip((times[sel] - phase.t_start) / phase.duration, 0.0, 1.0)
            w_stance, w_other, w_landing = (float(i == footstep) for i in phase.indices)
            stance, moving = side_index(phase.stance.side), side_index(phase.other.side)
            expected_feet[sel, stance] = w_stance
            if phase.state is WalkState.SINGLE_SUPPORT:
                s = smoothstep(lam)
                expected_feet[sel, moving] = (1 - s) * w_other + s * w_landing
                expected_zmp[sel] = w_stance
            else:
                expected_feet[sel, moving] = w_other
                middle = 0.5 * (w_stance + w_other)
                if phase.state is WalkState.INITIALIZE:
                    expected_zmp[sel] = (1 - lam) * middle + lam * w_stance
                elif phase.state is WalkState.DOUBLE_SUPPORT:
                    to = middle if k == len(plan.phases) - 2 else w_other
                    expected_zmp[sel] = (1 - lam) * w_stance + lam * to
                else:
                    expected_zmp[sel] = middle
        assert feet.tobytes() == expected_feet.tobytes()
        assert zmp.tobytes() == expected_zmp.tobytes()


@pytest.mark.parametrize("turn", [0.0, 0.1, -0.3])
def test_a_few_feet_sampled_on_floats_equal_the_plain_computation(turn):
    plan = _turning_plan(turn)
    starts = [p.t_start for p in plan.phases]
    rng = np.random.default_rng(2)
    cases = [t + 0.004 * np.arange(1, 6) for t in rng.uniform(-0.01, plan.end_time + 0.3, 300)]
    for start in starts:  # at, just before and just after every phase boundary
        cases += [start + np.array([-1e-9, -5e-10, 0.0, 5e-10, 1e-9]),
                  start + np.array([-2e-9, 1e-12, 3e-9]), np.array([start])]
    cases += [np.array([]), np.array([0.5, 0.2, 0.9]), np.array([plan.end_time + 5.0])]
    for times in cases:
        got, plain = plan.sample_feet(times), _reference_sample(plan, times)
        for name in ("state", "stance_side", "zmp", "feet", "foot_yaws"):
            x, y = getattr(got, name), getattr(plain, name)
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), (name, times)


def test_times_off_the_grid_or_not_finite_are_computed():
    plan = _turning_plan(0.1)
    plan.cache_on_grid(0.02)
    for times in (np.array([np.nan, 0.02]), np.array([np.inf]), np.array([-np.inf, 0.0]),
                  np.array([0.02, np.nan]), np.array([0.0200000001, 0.04]),
                  np.array([0.02 + 5e-10, 0.04]), np.array([-0.02, 0.0]),
                  np.array([0.04, 0.02 + 2e-9]), np.array([0.04, 0.02 - 5e-10])):
        with np.errstate(invalid="ignore"):
            k = np.rint(times / 0.02)  # the plain test of the grid
            on_grid = k.min() >= 0 and np.allclose(k * 0.02, times, rtol=0.0, atol=1e-9)
            plain = _reference_sample(plan, 0.02 * k if on_grid else times)
            _same(plan.sample(times), plain)


def _windows(plan, fresh, grid, cycles):
    """Each cycle's window of ``plan`` (``grid`` from the cycle's time), from the first
    cycle on; at cycle 150 both plans replan beyond the window, as the framework does."""
    for cycle in range(1, cycles):
        t = 0.02 * cycle
        if cycle == 150:
            first = plan.phase_at(t + grid[-1]).step + 3
            f = plan.footsteps[first]
            plan.replace_footsteps(first, [Footstep(f.x + 0.01, f.y, f.yaw, f.side),
                                           *plan.footsteps[first + 1:]])
            fresh.replace_footsteps(first, plan.footsteps[first:])
        yield cycle, plan.window(t + grid)[0]


def test_the_shift_response_of_windows_is_the_windows_own_bit_for_bit():
    """The rows kept per footstep (shift_response of a window's times) are what the
    window's own samples give, across cycles, footsteps, cache growth and replans."""
    plan, fresh = _turning_plan(n=20), _turning_plan(n=20)
    plan.cache_on_grid(0.02)
    for cycle, sample in _windows(plan, fresh, 0.02 * np.arange(-1, 83), 400):
        step = plan.phase_at(0.02 * cycle).step
        for footstep in (step + 2, step + 3):
            feet, zmp = plan.shift_response(sample.times, footstep)
            expected = fresh.shift_response(sample.times.copy(), footstep)
            assert not feet.flags.writeable
            assert feet.tobytes() == expected[0].tobytes()
            assert zmp.tobytes() == expected[1].tobytes()


@pytest.mark.parametrize("turning", [False, True])
def test_the_zmp_boxes_of_windows_are_the_windows_own_bit_for_bit(turning):
    """The rows kept per frame (zmp_boxes of a window's times) are what the window's
    own times give, through frames that stay, jitter below 1e-12 rad or change
    every cycle (clearing the boxes' cache), cache growth and a replan."""
    plan, fresh = _turning_plan(n=60), _turning_plan(n=60)
    plan.cache_on_grid(0.02)
    fresh.cache_on_grid(0.02)
    rng = np.random.default_rng(3)
    generations = set()
    for cycle, sample in _windows(plan, fresh, 0.02 * np.arange(0, 82), 1300):
        yaw = (rng.uniform(-1.0, 1.0) if turning and cycle % 3 else 0.1 * (cycle // 40)
               + rng.choice([0.0, 1e-14]))
        lower, upper = plan.zmp_boxes(sample.times, yaw)
        expected = fresh.zmp_boxes(sample.times.copy(), yaw)
        assert lower.tobytes() == expected[0].tobytes()
        assert upper.tobytes() == expected[1].tobytes()
        generations.add(plan._box_generation)
    assert len(generations) > 1 if turning else generations == {0}


def _same_phases(a, b):
    fields = Phase.__dataclass_fields__
    return len(a) == len(b) and all(
        all(np.asarray(getattr(p, f)).tobytes() == np.asarray(getattr(q, f)).tobytes()
            if isinstance(getattr(p, f), np.ndarray) else getattr(p, f) == getattr(q, f)
            for f in fields)
        for p, q in zip(a, b, strict=True))


@pytest.mark.parametrize("seed", range(5))
def test_a_replan_lays_out_the_phases_a_new_plan_would(seed):
    """replace_footsteps keeps the phases before the replaced steps and lays out the
    rest from there: the phases of a plan made anew, bit for bit."""
    rng = np.random.default_rng(seed)
    plan = _turning_plan(n=12)
    for _ in range(15):
        first = int(rng.integers(2, len(plan.footsteps) + 1))
        tail = [Footstep(f.x + rng.normal(scale=0.01), f.y, f.yaw + rng.normal(scale=0.05),
                         f.side) for f in plan.footsteps[first:]]
        change = rng.integers(-1, 2)  # two steps dropped, none, or two added
        if change < 0 and len(tail) > 2:
            tail = tail[:-2]
        elif change > 0 and len(tail) >= 2:
            tail += [Footstep(f.x + 0.1, f.y, f.yaw, f.side) for f in tail[-2:]]
        plan.replace_footsteps(first, tail)
        anew = GaitPlan(plan.footsteps, plan.timings, plan.foot, 0.509, t_start=0.2)
        assert _same_phases(plan.phases, anew.phases)


def test_samples_are_the_same_in_any_batch():
    """What lets the grid cache grow by any lead: each sample alone decides its values
    (split at random, the batches give the whole's bytes)."""
    plan = _turning_plan(turn=0.3, n=20)
    times = 0.02 * np.arange(0, int(plan.end_time / 0.02) + 60)
    whole = plan.sample(times)
    rng = np.random.default_rng(0)
    for _ in range(30):
        cuts = np.sort(rng.choice(np.arange(1, times.size), size=rng.integers(1, 30),
                                  replace=False))
        parts = [plan.sample(times[a:b]) for a, b in zip([0, *cuts], [*cuts, times.size],
                                                         strict=True)]
        for f in GaitSample.__dataclass_fields__:
            joined = np.concatenate([getattr(p, f) for p in parts])
            assert joined.tobytes() == getattr(whole, f).tobytes(), f


@pytest.mark.parametrize("seed", range(5))
def test_a_replan_moving_one_footstep_lays_out_the_phases_a_new_plan_would(seed):
    """As the framework replans at a touchdown: one footstep moved, the later ones the
    same objects (their phases are kept), bit for bit a plan made anew."""
    rng = np.random.default_rng(seed)
    plan = _turning_plan(n=12)
    for _ in range(15):
        index = int(rng.integers(2, len(plan.footsteps)))
        f = plan.footsteps[index]
        moved = Footstep(f.x + rng.normal(scale=0.01), f.y + rng.normal(scale=0.01), f.yaw,
                         f.side)
        last = plan.phases[-1]
        plan.replace_footsteps(index, [moved, *plan.footsteps[index + 1:]])
        anew = GaitPlan(plan.footsteps, plan.timings, plan.foot, 0.509, t_start=0.2)
        assert _same_phases(plan.phases, anew.phases)
        assert (plan.phases[-1] is last) == (index <= len(plan.footsteps) - 4)
