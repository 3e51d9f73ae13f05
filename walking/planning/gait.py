"""The gait plan: footsteps laid out in time, and the references sampled from it.

Phases are laid out by running the state machine's own transition function ahead
of time, so the plan and the online state machine can never disagree. From the
phases come the references of Sect. 4.2-4.3 at any times:

- ZMP, eq. (2): at the support foot centre in single support, moving linearly to
  the next foot in double support (to the middle of the feet in the last one, and
  from the middle onto the first support foot while initializing).
- Hip, eq. (3): the analytic LIPM solution over each step (single + double
  support), from the middle of the feet at lift-off to the middle at landing.
- Feet: the stance foot fixed, the swing foot on a Bezier curve (swing height).
  A swing may lift off late (:meth:`GaitPlan.delay_lift_off`, the robot's wait
  for a landing to settle): its single support lasts that much longer, the
  swing keeps its duration, and every later phase moves by as much.
- Leg masses, Sect. 4.3: each leg's mass midway between its foot and the hip. In
  single support this is the paper's "midpoint of the ZMP and the hip" for the
  stance leg (the ZMP reference is the foot centre); in double support the
  paper's wording would drag the stance leg's mass along with the ZMP towards the
  other foot, which no leg does, so the foot is used throughout.
- ZMP bounds, eq. (12): the axis-aligned box inside the support foot shrunk by
  ``zmp_scale``; in double support the box slides linearly from one foot's box to
  the other's with the ZMP reference, so it always lies inside the true support
  polygon (every point of it is a convex combination of points of the two feet).
"""

import bisect
import dataclasses
import math
import struct
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from walking.exceptions import ModelDefinitionError, check_positive
from walking.planar import wrap
from walking.planning.footsteps import Footstep, Side
from walking.planning.support import convex_hull, foot_corners, inner_box
from walking.planning.swing import swing_height, swing_progress
from walking.state_machine import PhaseTimings, WalkState, next_state

#: Order of the feet in every per-side array: index 0 is the left foot.
SIDES = (Side.LEFT, Side.RIGHT)
#: The corners of a box about its centre, in units of its half sizes.
_CORNERS = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]])
#: Memoised boxes kept at most (a long walk turns through many frames).
_MEMO_SIZE = 4096
#: Grid samples the cache grows by beyond what is asked: a replan (every touchdown,
#: where the command moves the landing) cuts the cache back to before the step it
#: changes, so most of a longer lead would be sampled only to be dropped. Each
#: sample is computed alone (the same values in any batch).
_GROW_AHEAD = 64

# The columns of GaitPlan._constants_row: a phase's constants, one row of floats.
_STATE, _STEP, _STANCE, _MOVING, _T0, _DURATION = range(6)
_ZMP_FROM, _ZMP_TO, _BOX_FROM, _BOX_TO = slice(6, 8), slice(8, 10), slice(10, 14), slice(14, 18)
_SEGMENT = 18  # 1 in a step (the hip's eq. (3) segment), 0 standing
_HIP, _A, _B, _DEN, _H_T0, _H_TF = slice(19, 21), slice(21, 23), slice(23, 25), slice(
    25, 26), slice(26, 27), slice(27, 28)  # the hip: standing, or the segment's constants
_P_STANCE, _STANCE_YAW, _P_OTHER, _OTHER_YAW = slice(28, 30), 30, slice(31, 33), 33
_SWINGS = 34  # 1 in a single support
_START, _TRAVEL, _TURN = slice(35, 37), slice(37, 39), 39
_ROW_SIZE = 40


def side_index(side: Side) -> int:
    """Index of a foot in per-side arrays (0 left, 1 right)."""
    return 0 if side is Side.LEFT else SIDES.index(side)


def _foot_key(foot: Footstep) -> tuple:
    """A footstep's exact identity (bit patterns: -0.0 is not 0.0), for memos."""
    return struct.pack("<3d", foot.x, foot.y, foot.yaw), foot.side


def _inside_hull(corners: np.ndarray, hull: np.ndarray) -> bool:
    """Whether every point of ``corners`` (c, 2) lies within 1e-12 m of the convex
    polygon ``hull`` (k, 2): :func:`~walking.planning.support.distance_outside` of
    each, at once (the same arithmetic per point)."""
    edges = np.roll(hull, -1, axis=0) - hull  # (k, 2)
    rel = corners[:, None, :] - hull  # (c, k, 2)
    cross = edges[:, 0] * rel[..., 1] - edges[:, 1] * rel[..., 0]  # (c, k)
    out = ~np.all(cross >= 0, axis=1)
    if not out.any():
        return True
    rel = rel[out]
    t = np.clip(np.sum(rel * edges, axis=-1) / np.sum(edges * edges, axis=1), 0.0, 1.0)
    nearest = hull + t[..., None] * edges
    distance = np.min(np.linalg.norm(corners[out][:, None, :] - nearest, axis=-1), axis=1)
    return bool(np.all(distance <= 1e-12))


def _largest_scale(center: np.ndarray, half: np.ndarray, hull: np.ndarray
                   ) -> tuple[float, float] | None:
    """Where a box about ``center`` scaled by t leaves ``hull``, as (t below which it
    surely lies inside, t above which it surely does not); None when the centre is
    not strictly inside (then every scale is tested).

    Each corner ``center + t h`` stays left of edge ``e`` from ``P`` while
    ``cross(e, center - P) + t cross(e, h) >= 0``; the margins are far wider than
    rounding, and beyond the bound the corner is more than 1e-10 m out (the test's
    tolerance is 1e-12 m).
    """
    edges = np.roll(hull, -1, axis=0) - hull
    rel = center - hull
    a = edges[:, 0] * rel[:, 1] - edges[:, 1] * rel[:, 0]  # (k,)
    if not np.all(a > 0):
        return None
    h = half * _CORNERS  # (4, 2)
    b = edges[:, 0] * h[:, None, 1] - edges[:, 1] * h[:, None, 0]  # (4, k)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(b < 0, a / -b, np.inf)
    i, j = np.unravel_index(np.argmin(t), t.shape)
    t_star = float(t[i, j])
    if not np.isfinite(t_star):
        return None
    slope = -float(b[i, j]) / float(np.hypot(*edges[j]))  # distance out per unit of t
    return t_star - 1e-9, t_star + 1e-10 / slope + 1e-9


@dataclass(frozen=True)
class FootGeometry:
    """Sole size and the ZMP margin of eq. (12).

    Attributes:
        length: Sole length [m] (Table 1: 0.1 m).
        width: Sole width [m].
        zmp_scale: Fraction of the sole the ZMP is kept in (the paper: 0.9).
        swing_height: Peak height of the swing foot [m].
        swing_rise: Fraction of a swing to its apex (``walking.planning.swing``).
        swing_fall: Fraction of a swing from its apex down.
        swing_travel_end: Fraction of a swing by which its horizontal travel ends.
    """

    length: float = 0.1
    width: float = 0.05
    zmp_scale: float = 0.9
    swing_height: float = 0.05
    swing_rise: float = 0.5
    swing_fall: float = 0.5
    swing_travel_end: float = 1.0


@dataclass(frozen=True)
class Phase:
    """One phase of the plan.

    Attributes:
        state: The state machine's state during the phase.
        t_start: Start time [s].
        duration: Duration [s] (``inf`` for the final IDLE).
        step: Index of the step this phase belongs to (-1 before the first).
        stance: The support foot (in IDLE, the foot that supports first or last).
        other: The other foot at the start of the phase.
        landing: Where the other foot lands (same as ``other`` unless swinging).
        zmp_from: ZMP reference at the start, of shape (2,) [m].
        zmp_to: ZMP reference at the end, of shape (2,) [m].
        box_from: ZMP box at the start, of shape (2, 2) [m].
        box_to: ZMP box at the end, of shape (2, 2) [m].
        indices: Indices in the plan's footsteps of ``stance``, ``other`` and
            ``landing``.
        box_feet: The feet whose box ``box_from`` and ``box_to`` are (one foot, or
            the two of a pair box), to build them in another frame.
    """

    state: WalkState
    t_start: float
    duration: float
    step: int
    stance: Footstep
    other: Footstep
    landing: Footstep
    zmp_from: np.ndarray
    zmp_to: np.ndarray
    box_from: np.ndarray
    box_to: np.ndarray
    indices: tuple[int, int, int]
    box_feet: tuple[tuple[Footstep, ...], tuple[Footstep, ...]]


@dataclass(frozen=True)
class GaitSample:
    """The plan sampled at N times; per-side arrays are indexed by :data:`SIDES`.

    Attributes:
        times: Sample times, of shape (N,) [s].
        state: WalkState value per sample, of shape (N,).
        step: Step index per sample, of shape (N,).
        stance_side: Index of the support foot per sample, of shape (N,).
        zmp: ZMP reference, of shape (N, 2) [m].
        zmp_lower: Lower corner of the ZMP box, of shape (N, 2) [m].
        zmp_upper: Upper corner of the ZMP box, of shape (N, 2) [m].
        hip: Hip reference, of shape (N, 2) [m].
        feet: Foot positions (x, y, z), of shape (N, 2, 3) [m].
        foot_yaws: Foot headings, of shape (N, 2) [rad]; a swing foot turns from
            its lift-off to its landing heading along the horizontal swing's
            smoothstep.
        leg_masses: Leg-mass references, of shape (N, 2, 2) [m].
    """

    times: np.ndarray
    state: np.ndarray
    step: np.ndarray
    stance_side: np.ndarray
    zmp: np.ndarray
    zmp_lower: np.ndarray
    zmp_upper: np.ndarray
    hip: np.ndarray
    feet: np.ndarray
    foot_yaws: np.ndarray
    leg_masses: np.ndarray


class FeetSample(NamedTuple):
    """The part of a :class:`GaitSample` a command of the feet needs (same meaning)."""

    state: np.ndarray
    stance_side: np.ndarray
    zmp: np.ndarray
    feet: np.ndarray
    foot_yaws: np.ndarray


class GaitPlan:
    """Footsteps in time: phases from the state machine, references on demand."""

    def __init__(
        self,
        footsteps: list[Footstep],
        timings: PhaseTimings,
        foot: FootGeometry,
        com_height: float,
        t_start: float = 0.0,
        g: float = 9.81,
    ):
        """Lay out the phases.

        Args:
            footsteps: Initial pair (support first), then the steps in order; see
                :mod:`walking.planning.footsteps`.
            timings: Phase durations.
            foot: Sole geometry and ZMP margin.
            com_height: Height of the LIPM behind the hip reference, l_h [m].
            t_start: When the walking command arrives [s].
            g: Gravity [m/s^2].
        """
        if len(footsteps) < 2:
            raise ModelDefinitionError("a gait plan needs at least the initial pair of feet")
        self.footsteps = list(footsteps)
        self.timings, self.foot = timings, foot
        self.omega = float(np.sqrt(g / com_height))
        self._t_start = t_start
        self._box_memo: dict = {}  # footstep -> its box, plan frame
        self._pair_memo: dict = {}  # (footstep, footstep) -> their box, plan frame
        self._lift_delays: dict[int, float] = {}  # step -> its swing's late lift-off [s]
        self.phases = self._lay_out(t_start)
        self._set_starts()
        self._grid: float | None = None
        self._cache: GaitSample | None = None
        # per cached sample, beside the cache: its phase index, its fraction of the
        # phase, and whatever derived rows callers registered (add_derived)
        self._rows: dict[str, np.ndarray] = {}
        self._derive: dict[str, Callable[[GaitSample], np.ndarray]] = {}
        # (feet, frame yaw) -> box in that frame, keyed by the feet's hash: (hash,
        # yaw) -> (feet, box), and (feet, yaw) -> box where two feet share a hash
        self._boxes: dict = {}
        self._box_collisions: dict = {}
        self._box_generation = 0  # counts the clearings of _boxes

    def _set_starts(self) -> None:
        self._starts = np.array([p.t_start for p in self.phases])
        self._start_list = self._starts.tolist()
        # phase index -> its support and reach polygons, read-only: valid until the
        # phases change (every change lays them out again and comes here)
        self._supports: dict[int, np.ndarray] = {}
        self._reaches: dict[int, np.ndarray] = {}
        self._constants: dict[int, tuple] = {}  # phase index -> its sampling constants
        self._constant_rows: dict[int, list[float]] = {}  # phase index -> _constants_row
        self._feet_hashes: dict[int, tuple[int, int]] = {}  # phase index -> box feet's
        # (phase index, frame yaw) -> (_box_generation, its two boxes from _boxes):
        # valid while _boxes keeps the entries they came from
        self._phase_boxes: dict[tuple[int, float], tuple[int, tuple]] = {}
        # shift_response and zmp_boxes of the cached grid rows (_shift_rows, _box_rows)
        self._shift_memo: tuple | None = None
        self._box_row_memo: tuple | None = None

    def cache_on_grid(self, dt: float) -> None:
        """Remember samples at multiples of ``dt`` [s] (the control period): a
        controller samples its horizon on that grid every cycle, so each grid
        time is computed once. Other times are computed as before."""
        check_positive(dt=dt)
        self._grid, self._cache, self._rows = float(dt), None, {}
        self._steps = np.arange(0, dtype=float)

    def add_derived(self, name: str, derive: Callable[[GaitSample], np.ndarray]) -> None:
        """Cache ``derive(samples)`` beside the grid samples (see :meth:`window`).

        ``derive`` takes samples (N) and returns an array whose first axis is N, each
        row computed from its own sample alone (so rows can be computed in any
        batch and dropped with the samples a replan changes).
        """
        self._derive[name] = derive
        self._rows = {}
        self._cache = None

    def replace_footsteps(self, first: int, footsteps: list[Footstep]) -> None:
        """Replan: ``footsteps`` replace the plan's from index ``first`` on.

        The phases are laid out again; those that end before the first replaced
        footstep is lifted are unchanged (the layout depends only on the
        footsteps before them), so a caller that keeps ``first`` beyond what it
        has already used sees a continuous plan.

        Raises:
            ModelDefinitionError: ``first`` inside the initial pair or beyond the
                plan, or sides that do not alternate.
        """
        if not 2 <= first <= len(self.footsteps):
            raise ModelDefinitionError(
                f"replanning starts after the initial pair and within the plan's "
                f"{len(self.footsteps)} footsteps, got index {first}")
        new = self.footsteps[:first] + list(footsteps)
        if any(a.side is b.side for a, b in zip(new[2:], new[3:], strict=False)):
            raise ModelDefinitionError("replanned footsteps must alternate sides")
        # phases of steps before first - 3 stay as they were (step k lands footstep
        # k + 2, and the last step's double support changes when steps are added)
        j = next((k for k, p in enumerate(self.phases) if p.step >= first - 3),
                 len(self.phases))
        kept = self.phases[j].t_start if j < len(self.phases) else np.inf
        same_from = None  # where the footsteps become the present ones again
        if len(new) == len(self.footsteps):
            same_from = len(new)
            while same_from > first and new[same_from - 1] is self.footsteps[same_from - 1]:
                same_from -= 1
        self.footsteps, present = new, self.phases
        constants, rows = self._constants, self._constant_rows
        self.phases = self._lay_out(self._t_start, j, same_from)
        self._set_starts()
        changed = self._changed_phases(present, j)
        if changed is None:  # the phases moved in time: keep the samples before them
            self._cut_cache(kept)
        else:  # the same phases, some sampling other values: resample their rows alone
            self._constants = {k: c for k, c in constants.items() if k not in changed}
            self._constant_rows = {k: r for k, r in rows.items() if k not in changed}
            self._resample(changed)

    def delay_lift_off(self, time: float, delay: float) -> float:
        """The swing of the single support in force at ``time`` lifts off ``delay``
        [s] after the phase's start (a later lift-off than asked before).

        The single support lasts that much longer, the swing keeps its duration
        (:meth:`swing_window`), and every later phase starts as much later; the
        footsteps are unchanged. Cached samples from the phase's start on are
        dropped.

        Returns:
            How much later the later phases now start [s] (>= 0).

        Raises:
            ModelDefinitionError: ``time`` not in a step's single support, or a
                delay shorter than the one in force or beyond the phase.
        """
        k = max(bisect.bisect_right(self._start_list, time + 1e-9) - 1, 0)
        phase = self.phases[k]
        before = self._lift_delays.get(phase.step, 0.0)
        if phase.state is not WalkState.SINGLE_SUPPORT or phase.step < 0:
            raise ModelDefinitionError(f"at t = {time:.3f} s no swing is in force")
        if not before <= delay < phase.duration:
            raise ModelDefinitionError(
                f"a lift-off delay goes from {before} s up to the phase's "
                f"{phase.duration} s, got {delay}")
        extra = float(delay) - before
        if extra == 0.0:
            return 0.0
        self._lift_delays[phase.step] = float(delay)
        self.phases = [*self.phases[:k], dataclasses.replace(
            phase, duration=phase.duration + extra)] + [
            dataclasses.replace(p, t_start=p.t_start + extra) for p in self.phases[k + 1:]]
        self._set_starts()
        self._cut_cache(phase.t_start)
        return extra

    def swing_window(self, phase: Phase) -> tuple[float, float]:
        """When the swing of ``phase`` starts and how long it lasts [s]: the phase's
        own start and duration, but for a single support whose lift-off is
        delayed (:meth:`delay_lift_off`)."""
        if phase.state is WalkState.SINGLE_SUPPORT:
            d = self._lift_delays.get(phase.step)
            if d:
                return phase.t_start + d, phase.duration - d
        return phase.t_start, phase.duration

    def _changed_phases(self, present: list[Phase], first: int) -> set[int] | None:
        """The indices of the phases, from ``first`` on, that sample other values than
        the ``present`` layout's at the same index; None where the two layouts differ
        in their phases' times or states (then rows belong to other phases).

        A phase samples what its own fields hold, and a double support its single
        support's lift-off foot too (:meth:`_phase_constants`). It is unchanged when
        it is the present one, or holds the same footsteps (the same objects: the
        values are then the same, bit for bit) with the same times and arrays.
        """
        phases = self.phases
        if len(phases) != len(present):
            return None
        changed: set[int] = set()
        for k in range(first, len(phases)):
            new, old = phases[k], present[k]
            if new is old:
                continue
            if (new.state is not old.state or new.t_start != old.t_start
                    or new.duration != old.duration or new.step != old.step):
                return None
            if (new.stance is not old.stance or new.other is not old.other
                    or new.landing is not old.landing
                    or any(a.tobytes() != b.tobytes() for a, b in (
                        (new.zmp_from, old.zmp_from), (new.zmp_to, old.zmp_to),
                        (new.box_from, old.box_from), (new.box_to, old.box_to)))
                    or (new.state is WalkState.DOUBLE_SUPPORT
                        and _lift_off(phases, k) is not _lift_off(present, k))):
                changed.add(k)
        return changed

    def _resample(self, changed: set[int]) -> None:
        """Cached rows of the ``changed`` phases computed again, the others kept
        (new read-only arrays: views handed out before keep their values)."""
        if self._cache is None or not changed:
            return
        index, ks = self._rows["_phase"], sorted(changed)  # (sorted, as the grid's times)
        starts = np.searchsorted(index, ks, "left").tolist()
        ends = np.searchsorted(index, ks, "right").tolist()
        runs = [(a, b) for a, b in zip(starts, ends, strict=True) if b > a]
        if not runs:
            return
        rows = np.concatenate([np.arange(a, b) for a, b in runs])
        fresh = self._sample(self._cache.times[rows])
        derived = {name: derive(fresh) for name, derive in self._derive.items()}

        def spliced(kept: np.ndarray, part: np.ndarray) -> np.ndarray:
            a = kept.copy()
            a[rows] = part
            a.setflags(write=False)
            return a

        self._cache = GaitSample(**{
            f: getattr(self._cache, f) if f == "times"
            else spliced(getattr(self._cache, f), getattr(fresh, f))
            for f in GaitSample.__dataclass_fields__})
        self._rows.update({name: spliced(self._rows[name], part)
                           for name, part in derived.items()})

    def _cut_cache(self, t: float) -> None:
        """Drop the cached samples at and after ``t`` [s] (a replan changed them)."""
        if self._cache is not None:
            n = int(np.ceil(t / self._grid - 1e-9)) if np.isfinite(t) else None
            self._cache = GaitSample(**{f: getattr(self._cache, f)[:n]
                                        for f in GaitSample.__dataclass_fields__}) if n else None
            self._rows = {k: v[:n] for k, v in self._rows.items()} if n else {}

    @property
    def phase_starts(self) -> np.ndarray:
        """Start time of each phase, shape (len(phases),) [s]."""
        return self._starts

    @property
    def n_steps(self) -> int:
        """Number of steps (footsteps after the initial pair)."""
        return len(self.footsteps) - 2

    @property
    def end_time(self) -> float:
        """When the robot stands still again [s]."""
        return self.phases[-1].t_start

    def _box(self, foot: Footstep) -> np.ndarray:
        return inner_box(foot, self.foot.length, self.foot.width, self.foot.zmp_scale)

    def _plan_box(self, foot: Footstep) -> np.ndarray:
        """:meth:`_box` of a footstep of the plan (memoised: replans keep most)."""
        key = _foot_key(foot)
        box = self._box_memo.get(key)
        if box is None:
            if len(self._box_memo) > _MEMO_SIZE:
                self._box_memo.clear()
            box = self._box_memo[key] = self._box(foot)
            box.setflags(write=False)
        return box

    def _plan_pair_box(self, a: Footstep, b: Footstep) -> np.ndarray:
        """:meth:`_pair_box` of two footsteps of the plan (memoised)."""
        key = (_foot_key(a), _foot_key(b))
        box = self._pair_memo.get(key)
        if box is None:
            if len(self._pair_memo) > _MEMO_SIZE:
                self._pair_memo.clear()
            box = self._pair_memo[key] = self._pair_box(a, b)
            box.setflags(write=False)
        return box

    def _pair_box(self, a: Footstep, b: Footstep) -> np.ndarray:
        """The ZMP box while both feet are down: their boxes' bounding box, shrunk
        about its centre until it lies inside the hull of the shrunk soles (for
        feet side by side and parallel, no shrinking is needed).

        The shrinking is a bisection on the scale whose every test is decided as
        the exact test would (:func:`_largest_scale` settles the ones far from
        the boundary; the rest are tested).
        """
        boxes = np.stack([self._box(a), self._box(b)])
        box = np.array([boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)])
        f = self.foot
        hull = convex_hull(np.vstack([foot_corners(ft, f.length, f.width, f.zmp_scale)
                                      for ft in (a, b)]))
        center, half = box.mean(axis=0), 0.5 * (box[1] - box[0])

        def inside(t: float) -> bool:
            return _inside_hull(center + t * half * _CORNERS, hull)

        if inside(1.0):
            return box
        bounds = _largest_scale(center, half, hull)
        low, high = 0.0, 1.0
        for _ in range(30):  # bisection on the scale, to ~1e-9 of the box
            mid = (low + high) / 2
            if bounds is not None and mid < bounds[0]:
                ok = True
            elif bounds is not None and mid > bounds[1]:
                ok = False
            else:
                ok = inside(mid)
            low, high = (mid, high) if ok else (low, mid)
        return np.array([center - low * half, center + low * half])

    def _lay_out(self, t_start: float, kept: int = 0, same_from: int | None = None
                 ) -> list[Phase]:
        """The phases from the footsteps; the first ``kept`` phases of the present
        layout are kept (their footsteps unchanged) and the layout goes on from the
        last of them, as it went on from there before (from the second on: the
        initial IDLE and INITIALIZE lay out alike). ``same_from``: the footsteps
        from that index on are the present layout's (the same objects, as many):
        from the single support of that step on, which reads those alone, the
        present phases are kept too."""
        f, present = self.footsteps, self.phases if same_from is not None else None
        if kept >= 2:
            phases = self.phases[:kept]
            previous = phases[-1]
            state, step = previous.state, previous.step
            t = previous.t_start + previous.duration
            # the loop's feet after that phase (after a DOUBLE_SUPPORT, the next
            # step sets ``other`` anew)
            stance, other, landing = previous.stance, previous.other, previous.landing
            i_stance, i_other, i_landing = previous.indices
            remaining = self.n_steps - (step + 1)  # each single support counts one
        else:
            stance, other = f[0], f[1]
            i_stance, i_other = 0, 1
            middle = 0.5 * (stance.position + other.position)
            pair = self._plan_pair_box(stance, other)
            phases = [Phase(WalkState.IDLE, 0.0, t_start, -1, stance, other, other,
                            middle, middle, pair, pair, (0, 1, 1),
                            ((stance, other), (stance, other)))]
            state, t, step, remaining = WalkState.IDLE, t_start, -1, self.n_steps
            landing, i_landing = other, 1  # no step yet: the other foot stays where it is
        while True:
            state = next_state(state, np.inf, self.timings, True, remaining)
            duration = self.timings.duration(state)
            if state is WalkState.SINGLE_SUPPORT and step + 1 in self._lift_delays:
                duration = duration + self._lift_delays[step + 1]  # a late lift-off
            if state is WalkState.INITIALIZE:
                phase = Phase(state, t, duration, -1, stance, other, other, middle,
                              stance.position, pair, self._plan_box(stance), (0, 1, 1),
                              ((stance, other), (stance,)))
            elif state is WalkState.SINGLE_SUPPORT:
                step, remaining = step + 1, remaining - 1
                k = len(phases)
                if (present is not None and step >= same_from and k < len(present)
                        and present[k].step == step and present[k].t_start == t
                        and present[k].state is state):  # footsteps step on: unchanged
                    return phases + present[k:]
                if step > 0:  # the foot that just landed supports this step
                    stance, other = landing, stance
                    i_stance, i_other = i_landing, i_stance
                landing, i_landing = f[step + 2], step + 2
                box = self._plan_box(stance)
                phase = Phase(state, t, duration, step, stance, other, landing,
                              stance.position, stance.position, box, box,
                              (i_stance, i_other, i_landing), ((stance,), (stance,)))
            elif state is WalkState.DOUBLE_SUPPORT:
                last = remaining == 0
                to = 0.5 * (stance.position + landing.position) if last else landing.position
                box_to = self._plan_pair_box(stance, landing) if last else self._plan_box(landing)
                phase = Phase(state, t, duration, step, stance, landing, landing,
                              stance.position, to, self._plan_box(stance), box_to,
                              (i_stance, i_landing, i_landing),
                              ((stance,), (stance, landing) if last else (landing,)))
            else:  # back to IDLE after the last double support
                middle = 0.5 * (stance.position + landing.position)
                pair = self._plan_pair_box(stance, landing)
                phases.append(Phase(state, t, np.inf, step, stance, landing, landing,
                                    middle, middle, pair, pair,
                                    (i_stance, i_landing, i_landing),
                                    ((stance, landing), (stance, landing))))
                return phases
            phases.append(phase)
            t += duration

    def zmp_boxes(self, times: np.ndarray, yaw: float) -> tuple[np.ndarray, np.ndarray]:
        """The ZMP boxes of eq. (12) in the frame turned by ``yaw``: lower and upper
        corners (N, 2) [m], in that frame's coordinates.

        The boxes are axis-aligned in whatever frame the MPC's two planes are; a
        foot turned against that frame fits a smaller box (a sole at 90 degrees
        keeps half of each side). The MPC therefore works in a frame along the
        robot's heading, where the feet are nearly aligned with its planes.
        """
        times = np.asarray(times, dtype=float)
        rows = self._cache_rows(times)
        if rows is not None and rows[0] + rows[1] <= self._rows["_phase"].size:
            return self._box_rows(*rows, yaw)
        index, lams = self._index_and_lam(times)
        if lams is not None:
            return self._grid_boxes(index, lams, yaw)
        runs = self._runs(times, index)
        lower, upper = np.zeros((times.size, 2)), np.zeros((times.size, 2))
        for k, sel in runs:
            phase = self.phases[k]
            lam = np.clip((times[sel] - phase.t_start) / phase.duration, 0.0, 1.0)[:, None]
            start, end = (self._box_in(feet, yaw) for feet in phase.box_feet)
            box = (1 - lam[:, :, None]) * start + lam[:, :, None] * end
            lower[sel], upper[sel] = box[:, 0], box[:, 1]
        return lower, upper

    def _box_rows(self, first: int, n: int, yaw: float) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`zmp_boxes` of the cached grid rows ``first`` to ``first + n``.

        A row's box is its phase's two boxes (from ``_boxes``) mixed by its
        fraction, the same operations in any batch; so the rows are kept for the
        frame (yaw to 1e-12 rad) and only those that enter are computed, up to
        the end of the last phase they reach: each phase's boxes are found when
        it first enters, as they would be without the rows kept. The rows go
        when the cache's rows change (grown, cut by a replan, or reset) or
        ``_boxes`` is cleared (a new ``_box_generation``).
        """
        ry = round(float(yaw), 12)
        phase_rows = self._rows["_phase"]
        memo = self._box_row_memo  # (ry, phase rows, generation, first row, lower, upper)
        valid = (memo is not None and memo[0] == ry and memo[1] is phase_rows
                 and memo[2] == self._box_generation and memo[3] <= first)
        end = memo[3] + len(memo[4]) if valid else first
        if not valid or end < first + n:
            start = end if end >= first else first
            last = int(phase_rows[first + n - 1])
            stop = int(np.searchsorted(phase_rows, last, "right"))  # the phase's end
            generation = self._box_generation  # the boxes the rows come from
            lower, upper = self._grid_boxes(phase_rows[start:stop],
                                            self._rows["_lam"][start:stop], yaw)
            if start > first:  # the rows kept from first on, then the new ones
                a = first - memo[3]
                lower = np.concatenate([memo[4][a:], lower])
                upper = np.concatenate([memo[5][a:], upper])
            memo = self._box_row_memo = (ry, phase_rows, generation, first, lower, upper)
        a = first - memo[3]
        return memo[4][a:a + n].copy(), memo[5][a:a + n].copy()

    def _grid_boxes(self, index: np.ndarray, lams: np.ndarray, yaw: float
                    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`zmp_boxes` of samples on the grid, in the phases ``index`` (N,)
        (sorted) at fractions ``lams`` (N,): every phase's boxes at once."""
        phases, lengths = self._grid_runs(index)
        ry = round(float(yaw), 12)
        ends = []
        for k in phases:
            pair = self._phase_boxes.get((k, ry))
            if pair is None or pair[0] != self._box_generation:
                (a, b), (ha, hb) = self.phases[k].box_feet, self._box_feet_hashes(k)
                start = self._box_in(a, yaw, ha)
                # the same feet again: _box_in would find what it just returned
                end = start if ha == hb and a == b else self._box_in(b, yaw, hb)
                pair = (self._box_generation, (start, end))
                if len(self._phase_boxes) > 4096:
                    self._phase_boxes.clear()
                self._phase_boxes[(k, ry)] = pair
            ends.append(pair[1])
        which = np.repeat(np.arange(len(phases)), lengths)
        start, end = np.array(ends).transpose(1, 0, 2, 3)[:, which]  # (N, 2, 2) each
        lam = lams[:, None]
        box = (1 - lam[:, :, None]) * start + lam[:, :, None] * end
        return box[:, 0].copy(), box[:, 1].copy()

    def _box_feet_hashes(self, k: int) -> tuple[int, int]:
        """The hashes of phase ``k``'s two ``box_feet`` (computed once per layout)."""
        h = self._feet_hashes.get(k)
        if h is None:
            h = self._feet_hashes[k] = tuple(hash(f) for f in self.phases[k].box_feet)
        return h

    def _box_in(self, feet: tuple[Footstep, ...], yaw: float, h: int | None = None
                ) -> np.ndarray:
        """The box of one foot or a pair, in the frame turned by ``yaw``, cached by
        (feet, yaw to 1e-12 rad): the first box computed for a key is kept. ``h`` is
        ``hash(feet)``, if known."""
        ry = round(float(yaw), 12)
        h = hash(feet) if h is None else h
        entry = self._boxes.get((h, ry))
        if entry is not None:
            if entry[0] is feet or entry[0] == feet:
                return entry[1]
            box = self._box_collisions.get((feet, ry))
            if box is not None:
                return box
        c, s = math.cos(yaw), math.sin(yaw)  # libm's, as numpy's cos and sin are
        if len(feet) == 1:
            box = self._turned_box(feet[0], c, s, yaw)
        else:
            box = self._pair_box(*(Footstep(c * f.x + s * f.y, -s * f.x + c * f.y,
                                            f.yaw - yaw, f.side) for f in feet))
        if len(self._boxes) + len(self._box_collisions) > 4096:  # a long walk turns
            self._boxes.clear()  # through many frames
            self._box_collisions.clear()
            self._box_generation += 1
            self._phase_boxes.clear()
        if (h, ry) in self._boxes:
            self._box_collisions[(feet, ry)] = box
        else:
            self._boxes[(h, ry)] = (feet, box)
        return box

    def _turned_box(self, f: Footstep, c: float, s: float, yaw: float) -> np.ndarray:
        """``self._box`` of the footstep ``f`` in the frame turned by ``yaw`` (cosine
        ``c``, sine ``s``): inner_box's arithmetic on floats."""
        x, y = c * f.x + s * f.y, -s * f.x + c * f.y
        turned = f.yaw - yaw
        g = self.foot
        a, b = 0.5 * g.zmp_scale * g.length, 0.5 * g.zmp_scale * g.width
        cos, sin = abs(math.cos(turned)), abs(math.sin(turned))
        t = min(a / (a * cos + b * sin), b / (a * sin + b * cos))
        ha, hb = t * a, t * b
        return np.array([[x - ha, y - hb], [x + ha, y + hb]])

    def shift_response(self, times: np.ndarray, footstep: int) -> tuple[np.ndarray, np.ndarray]:
        """How the plan's samples move when footstep ``footstep`` moves by one metre
        (the timing and the other footsteps unchanged): what a replan from a
        landing elsewhere does to the plan.

        Args:
            times: Sample times, (N,) [s].
            footstep: Index of the footstep that moves.

        Returns:
            Each foot's displacement (N, 2) and the ZMP reference's (N,), which its
            box shares, per metre of the footstep's [m/m] (read-only views where
            ``times`` is a :meth:`window`'s: see :meth:`_shift_rows`).
        """
        times = np.asarray(times, dtype=float)
        rows = self._cache_rows(times)
        if rows is not None and rows[0] + rows[1] <= self._rows["_phase"].size:
            return self._shift_rows(*rows, footstep)
        feet, zmp = np.zeros((times.size, 2)), np.zeros(times.size)
        index, lams = self._index_and_lam(times)
        if lams is not None:
            return self._shift_on_grid(index, lams, footstep)
        for k, sel in self._runs(times, index):
            phase = self.phases[k]
            t0, duration = self.swing_window(phase)
            lam = (np.clip((times[sel] - t0) / duration, 0.0, 1.0)
                   if lams is None else lams[sel])
            w_stance, w_other, w_landing = (float(i == footstep) for i in phase.indices)
            stance, moving = self._phase_constants(k)[:2]
            feet[sel, stance] = w_stance
            if phase.state is WalkState.SINGLE_SUPPORT:
                s = swing_progress(lam, self.foot.swing_travel_end)
                feet[sel, moving] = (1 - s) * w_other + s * w_landing
                zmp[sel] = w_stance
            else:
                feet[sel, moving] = w_other
                middle = 0.5 * (w_stance + w_other)
                if phase.state is WalkState.INITIALIZE:
                    zmp[sel] = (1 - lam) * middle + lam * w_stance
                elif phase.state is WalkState.DOUBLE_SUPPORT:  # the last one closes the feet
                    to = middle if k == len(self.phases) - 2 else w_other
                    zmp[sel] = (1 - lam) * w_stance + lam * to
                else:  # standing between the feet
                    zmp[sel] = middle
        return feet, zmp

    def _shift_rows(self, first: int, n: int, footstep: int) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`shift_response` of the cached grid rows ``first`` to ``first + n``, as
        read-only views: each row is its own phase's and fraction's alone (the same
        operations in any batch), so a footstep's rows are computed once for the
        ``2 n`` rows from ``first`` (the windows of the cycles after, while they fit),
        until the cache's rows change (grown, cut by a replan, or reset)."""
        phase_rows = self._rows["_phase"]
        memo = self._shift_memo
        if (memo is None or memo[0] != footstep or memo[2] is not phase_rows
                or not memo[1] <= first <= first + n <= memo[1] + memo[4].size):
            span = slice(first, first + 2 * n)
            feet, zmp = self._shift_on_grid(phase_rows[span], self._rows["_lam"][span],
                                            footstep)
            feet.setflags(write=False)
            zmp.setflags(write=False)
            memo = self._shift_memo = (footstep, first, phase_rows, feet, zmp)
        a = first - memo[1]
        return memo[3][a:a + n], memo[4][a:a + n]

    def _shift_on_grid(self, index: np.ndarray, lam: np.ndarray, footstep: int
                       ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`shift_response` of sorted samples in the phases ``index`` (N,) at
        fractions ``lam`` (N,): each phase's case for all samples at once (the
        same operations per sample), the one that applies chosen per sample."""
        phases, lengths = self._grid_runs(index)
        rows = []
        for k in phases:
            phase = self.phases[k]
            w_stance, w_other, w_landing = (float(i == footstep) for i in phase.indices)
            stance, moving = self._phase_constants(k)[:2]
            middle = 0.5 * (w_stance + w_other)
            kind = {WalkState.SINGLE_SUPPORT: 0, WalkState.INITIALIZE: 1,
                    WalkState.DOUBLE_SUPPORT: 2}.get(phase.state, 3)
            to = middle if k == len(self.phases) - 2 else w_other  # the last DS closes
            rows.append((w_stance, w_other, w_landing, middle, to, stance, moving, kind))
        which = np.repeat(np.arange(len(phases)), lengths)
        table = np.array(rows)[which]  # (N, 8)
        ws, wo, wl, middle, to = (table[:, j] for j in range(5))
        stance, moving, kind = (table[:, j].astype(int) for j in range(5, 8))
        s = swing_progress(lam, self.foot.swing_travel_end)
        n = np.arange(index.size)
        feet = np.zeros((index.size, 2))
        feet[n, stance] = ws
        feet[n, moving] = np.where(kind == 0, (1 - s) * wo + s * wl, wo)
        zmp = np.where(kind == 0, ws, np.where(
            kind == 1, (1 - lam) * middle + lam * ws,
            np.where(kind == 2, (1 - lam) * ws + lam * to, middle)))
        return feet, zmp

    def phase_at(self, t: float) -> Phase:
        """The phase in force at time ``t`` [s]."""
        return self.phases[self._phase_index(t)]

    def _phase_index(self, t: float) -> int:
        return max(bisect.bisect_right(self._start_list, t + 1e-9) - 1, 0)

    def _runs(self, times: np.ndarray, index: np.ndarray | None = None
              ) -> list[tuple[int, slice | np.ndarray]]:
        """The phases ``times`` (N,) fall in (``index``, if known), ascending, each
        with the samples in it (a slice where the times are sorted, else a mask)."""
        if times.size == 0:
            return []
        if index is None and times.size <= 8:  # a few times: bisect beats numpy's overhead
            found = [max(bisect.bisect_right(self._start_list, t + 1e-9) - 1, 0)
                     for t in times.tolist()]
            if all(a <= b for a, b in zip(found, found[1:], strict=False)):
                cuts = [0, *(j for j in range(1, len(found)) if found[j] != found[j - 1]),
                        len(found)]
                return [(found[a], slice(a, b)) for a, b in zip(cuts[:-1], cuts[1:],
                                                                strict=True)]
            index = np.array(found)
        if index is None:
            index = np.clip(np.searchsorted(self._starts, times + 1e-9, "right") - 1, 0, None)
        step = np.diff(index)
        if not np.all(step >= 0):
            return [(int(k), index == k) for k in np.unique(index)]
        cuts = [0, *(np.flatnonzero(step) + 1).tolist(), index.size]
        return [(int(index[a]), slice(a, b)) for a, b in zip(cuts[:-1], cuts[1:], strict=True)]

    def _phase_constants(self, k: int) -> tuple:
        """What sampling phase ``k`` needs that does not depend on the time (computed
        once per layout): the stance and moving sides, the hip segment's constants
        (or the standing hip), and the swing's."""
        c = self._constants.get(k)
        if c is not None:
            return c
        phase = self.phases[k]
        stance, moving = side_index(phase.stance.side), side_index(phase.other.side)
        p_st = phase.stance.position
        if phase.state in (WalkState.SINGLE_SUPPORT, WalkState.DOUBLE_SUPPORT):
            late = self._lift_delays.get(phase.step, 0.0)  # the step's late lift-off
            if phase.state is WalkState.SINGLE_SUPPORT:
                t0, lift_off = phase.t_start, phase.other
            else:
                t0 = phase.t_start - self.timings.single_support_s - late
                lift_off = _lift_off(self.phases, k)
            tf = t0 + self.timings.step_s + late  # (x -/+ 0.0 is x, bit for bit)
            p_h0 = 0.5 * (p_st + lift_off.position)
            p_hf = 0.5 * (p_st + phase.landing.position)
            # eq. (3) as lipm_hip_segment evaluates it
            hip = (p_st, p_st - p_hf, p_h0 - p_st, np.sinh((t0 - tf) * self.omega), t0, tf)
        else:
            hip = 0.5 * (phase.stance.position + phase.other.position)
        swing = None
        if phase.state is WalkState.SINGLE_SUPPORT:
            # swing_trajectory's end points and apex (ground at 0 m)
            p0, p1 = phase.other.position, phase.landing.position
            z0 = z1 = 0.0
            peak = max(z0, z1) + self.foot.swing_height
            swing = (p0, p1 - p0, z0, z1, peak, float(wrap(phase.landing.yaw - phase.other.yaw)))
        c = self._constants[k] = (stance, moving, p_st, phase.other.position, hip, swing)
        return c

    def support_polygon(self, t: float) -> np.ndarray:
        """The true (unshrunk) support polygon at ``t``, of shape (k, 2) [m]
        (read-only: computed once per phase)."""
        k = self._phase_index(t)
        polygon = self._supports.get(k)
        if polygon is None:
            phase = self.phases[k]
            feet = [phase.stance]
            if phase.state is not WalkState.SINGLE_SUPPORT:
                feet.append(phase.other)
            polygon = self._supports[k] = self._hull(feet)
        return polygon

    def reach_polygon(self, t: float) -> np.ndarray:
        """Feet at ``t`` joined with the next footholds, of shape (k, 2) [m]
        (read-only: computed once per phase).

        Where the capture point may go without a fall: the feet on the ground, the
        foot about to land and the landing of the step after.
        """
        k = self._phase_index(t)
        polygon = self._reaches.get(k)
        if polygon is None:
            phase = self.phases[k]
            feet = {phase.stance, phase.other, phase.landing}
            # the phases are in time order: the first single support starting later
            later = next((p for p in self.phases[k + 1:] if p.t_start > phase.t_start
                          and p.state is WalkState.SINGLE_SUPPORT), None)
            if later is not None:
                feet.add(later.landing)
            polygon = self._reaches[k] = self._hull(feet)
        return polygon

    def _hull(self, feet) -> np.ndarray:
        """The convex hull (k, 2) [m] of the feet's soles, read-only (it is shared)."""
        corners = [foot_corners(ft, self.foot.length, self.foot.width) for ft in feet]
        hull = convex_hull(np.vstack(corners))
        hull.setflags(write=False)
        return hull

    def sample(self, times: np.ndarray) -> GaitSample:
        """Sample every reference at the given times.

        Args:
            times: Sample times, of shape (N,) [s].
        """
        times = np.asarray(times, dtype=float)
        k = self._grid_indices(times)
        return self._sample(times) if k is None else self._on_grid(k)

    def window(self, times: np.ndarray, *derived: str
               ) -> tuple[GaitSample, tuple[np.ndarray, ...]]:
        """:meth:`sample`, and the rows of the named :meth:`add_derived` arrays.

        Where ``times`` are consecutive control-grid times the arrays are read-only
        views of the plan's cache (no copy): for a controller that samples its
        horizon every cycle and does not write into it. Elsewhere they are
        computed as :meth:`sample` computes them.
        """
        times = np.asarray(times, dtype=float)
        span = self._consecutive(times)
        if span is None:
            k = self._grid_indices(times)
            if k is None:
                sample = self._sample(times)
                return sample, tuple(self._derive[name](sample) for name in derived)
            span = self._grid_span(k)
            if span is None:
                return self._on_grid(k), tuple(self._rows[name][k] for name in derived)
        first, n = span
        self._on_grid(np.array([first + n - 1]), views=True)  # grows the cache
        return (GaitSample(**{f: getattr(self._cache, f)[first:first + n]
                              for f in GaitSample.__dataclass_fields__}),
                tuple(self._rows[name][first:first + n] for name in derived))

    def _grid_indices(self, times: np.ndarray) -> np.ndarray | None:
        """Grid indices (N,) of ``times`` if all lie on the cached grid, else None."""
        if self._grid is None or not times.size:
            return None
        t0 = float(times.flat[0])
        if not math.isfinite(t0):
            return None  # the test below fails for it
        first = round(t0 / self._grid)  # rint of the first time
        if first < 0 or not abs(first * self._grid - t0) <= 1e-9:
            return None  # the first time alone fails the test below
        k = np.rint(times / self._grid)
        # np.allclose(k * grid, times, rtol=0, atol=1e-9), without its overhead
        if k.min() >= 0 and np.abs(k * self._grid - times).max() <= 1e-9:
            return k.astype(int)
        return None

    def _consecutive(self, times: np.ndarray) -> tuple[int, int] | None:
        """(first, n) when ``times`` (N,) lie on consecutive grid times, with the
        test :meth:`_grid_indices` makes (every time within 1e-9 s of its grid
        time, none before 0), else None (then that test decides)."""
        grid, n = self._grid, times.size
        if grid is None or not n or grid < 1e-6 or times.ndim != 1:
            return None
        t0 = float(times[0])
        if not math.isfinite(t0):
            return None
        first = round(t0 / grid)
        if first < 0:
            return None
        if self._steps.size < n:
            self._steps = np.arange(n, dtype=float)
        k = first + self._steps[:n]  # the grid indices rint(times / grid) then gives
        if np.abs(k * grid - times).max() <= 1e-9:
            return first, n
        return None

    @staticmethod
    def _grid_span(k: np.ndarray) -> tuple[int, int] | None:
        """(first, n) when the grid indices ``k`` are consecutive, else None."""
        first, n = int(k[0]), k.size
        if k[-1] - first == n - 1 and (n < 3 or np.all(np.diff(k) == 1)):
            return first, n
        return None

    def _on_grid(self, k: np.ndarray, views: bool = False) -> GaitSample | None:
        """Samples at grid indices ``k`` (N,), from the cache (grown as needed);
        None with ``views`` (the caller slices the grown cache)."""
        have = 0 if self._cache is None else self._cache.times.size
        need = int(k.max()) + 1
        fields = GaitSample.__dataclass_fields__
        if need > have:
            grown = self._sample(self._grid * np.arange(have, need + _GROW_AHEAD))
            rows = self._phase_rows(grown.times)
            rows.update({name: derive(grown) for name, derive in self._derive.items()})
            if self._cache is None:
                self._cache, self._rows = grown, rows
            else:
                self._cache = GaitSample(**{
                    f: np.concatenate([getattr(self._cache, f), getattr(grown, f)])
                    for f in fields})
                self._rows = {name: np.concatenate([self._rows[name], rows[name]])
                              for name in rows}
            for a in (*(getattr(self._cache, f) for f in fields), *self._rows.values()):
                a.setflags(write=False)
        if views:
            return None
        return GaitSample(**{f: getattr(self._cache, f)[k] for f in fields})

    def _phase_rows(self, times: np.ndarray) -> dict[str, np.ndarray]:
        """Each time's phase index and fraction of its phase (of its swing, in a
        single support: as the samplers have them)."""
        index = np.clip(np.searchsorted(self._starts, times + 1e-9, "right") - 1, 0, None)
        windows = np.array([self.swing_window(p) for p in self.phases])
        starts, durations = windows[index, 0], windows[index, 1]
        return {"_phase": index, "_lam": np.clip((times - starts) / durations, 0.0, 1.0)}

    def _cache_rows(self, times: np.ndarray) -> tuple[int, int] | None:
        """(first, n) when ``times`` is a slice of the cached grid times (a window's
        own times: the same memory), else None."""
        cache = self._cache
        if cache is None or times.ndim != 1 or times.strides != (8,) or not times.size:
            return None
        offset = (times.__array_interface__["data"][0]
                  - cache.times.__array_interface__["data"][0])
        first, rest = divmod(offset, 8)
        if rest or first < 0 or first + times.size > cache.times.size:
            return None
        return first, times.size

    @staticmethod
    def _grid_runs(index: np.ndarray) -> tuple[list[int], list[int]]:
        """The phases of sorted indices (N,) and how many samples each has."""
        first, last = int(index[0]), int(index[-1])
        bounds = np.searchsorted(index, np.arange(first, last + 2)).tolist()
        runs = [(k, b - a) for k, a, b in zip(range(first, last + 1), bounds[:-1],
                                              bounds[1:], strict=True) if b > a]
        return [k for k, _ in runs], [n for _, n in runs]

    def _index_and_lam(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Phase index per time, and (on the grid) each one's fraction of its phase."""
        rows = self._cache_rows(times)
        if rows is not None and rows[0] + rows[1] <= self._rows["_phase"].size:
            first, n = rows
            return self._rows["_phase"][first:first + n], self._rows["_lam"][first:first + n]
        k = self._grid_indices(times)
        if k is not None:
            self._on_grid(k, views=True)
            span = self._grid_span(k)
            if span is not None:
                first, n = span
                return (self._rows["_phase"][first:first + n],
                        self._rows["_lam"][first:first + n])
        index = np.clip(np.searchsorted(self._starts, times + 1e-9, "right") - 1, 0, None)
        return index, None

    def sample_feet(self, times: np.ndarray) -> FeetSample:
        """:meth:`sample`'s feet, their headings, the ZMP, the state and the support
        foot alone (the rest is not computed)."""
        times = np.asarray(times, dtype=float)
        k = self._grid_indices(times)
        if k is None:
            if times.size <= 8:
                return self._few_feet(times)
            return self._sample(times, feet_only=True)
        self._on_grid(k, views=True)  # grows the cache
        c = self._cache  # its five fields at k (copies, as _on_grid's sample has them)
        return FeetSample(c.state[k], c.stance_side[k], c.zmp[k], c.feet[k], c.foot_yaws[k])

    def _few_feet(self, times: np.ndarray) -> FeetSample:
        """:meth:`_sample` (``feet_only``) of a few times on floats: the same
        operations, one time at a time (numpy's clip, minimum and maximum written
        out, signed zeros included)."""
        runs = self._runs(times)
        if not all(isinstance(sel, slice) for _, sel in runs):  # unsorted times
            return self._sample(times, feet_only=True)
        state, stance_side, zmp, feet, foot_yaws = [], [], [], [], []
        for k, sel in runs:
            phase = self.phases[k]
            stance, moving, p_stance, p_other, _, swing = self._phase_constants(k)
            t0, duration = self.swing_window(phase)  # in a single support the ZMP stays
            (zf0, zf1), (zt0, zt1) = phase.zmp_from.tolist(), phase.zmp_to.tolist()
            sx, sy = p_stance.tolist()
            f = self.foot
            rise, fall, travel_end = f.swing_rise, f.swing_fall, f.swing_travel_end
            for t in times[sel].tolist():
                lam = (t - t0) / duration
                lam = 0.0 if lam < 0.0 else (1.0 if lam > 1.0 else lam)  # np.clip
                state.append(phase.state)
                stance_side.append(stance)
                zmp.append(((1 - lam) * zf0 + lam * zt0, (1 - lam) * zf1 + lam * zt1))
                foot, yaw = [None, None], [0.0, 0.0]
                foot[stance], yaw[stance] = (sx, sy, 0.0), phase.stance.yaw
                if swing is not None:
                    start, travel, z0, z1, peak, turn = swing
                    h = lam / travel_end
                    h = h if h < 1.0 else 1.0  # np.minimum
                    along = h * h * (3.0 - 2.0 * h)  # swing_progress
                    up = lam / rise
                    up = up if up < 1.0 else 1.0  # np.minimum
                    down = (lam - (1.0 - fall)) / fall
                    down = down if down > 0.0 else 0.0  # np.maximum
                    if lam <= rise:
                        z = z0 + up * up * (3.0 - 2.0 * up) * (peak - z0)
                    else:
                        z = peak + down * down * (3.0 - 2.0 * down) * (z1 - peak)
                    foot[moving] = (start[0] + along * travel[0],
                                    start[1] + along * travel[1], z)
                    yaw[moving] = phase.other.yaw + along * turn
                else:
                    foot[moving] = (*p_other.tolist(), 0.0)
                    yaw[moving] = phase.other.yaw
                feet.append(foot)
                foot_yaws.append(yaw)
        return FeetSample(np.array(state, dtype=int), np.array(stance_side, dtype=int),
                          np.array(zmp, dtype=float).reshape(-1, 2),
                          np.array(feet, dtype=float).reshape(-1, 2, 3),
                          np.array(foot_yaws, dtype=float).reshape(-1, 2))

    def _sample(self, times: np.ndarray, feet_only: bool = False) -> GaitSample | FeetSample:
        """:meth:`sample` (or :meth:`sample_feet`) computed from the phases: each
        time's phase constants gathered (:meth:`_constants_row`), then every time at
        once, with the operations a phase at a time would make."""
        N = times.size
        index = np.searchsorted(self._starts, times + 1e-9, "right") - 1  # each one's phase
        index[index < 0] = 0  # (before the plan: its first phase)
        first = int(index.min()) if N else 0
        R = np.array([self._constants_row(k) for k in range(first, int(index.max()) + 1)]
                     if N else [], dtype=float).reshape(-1, _ROW_SIZE)[index - first]
        state, step = R[:, _STATE].astype(int), R[:, _STEP].astype(int)
        stance_side, moving = R[:, _STANCE].astype(int), R[:, _MOVING].astype(int)
        lam = np.clip((times - R[:, _T0]) / R[:, _DURATION], 0.0, 1.0)[:, None]
        zmp = (1 - lam) * R[:, _ZMP_FROM] + lam * R[:, _ZMP_TO]
        every = np.arange(N)
        feet, foot_yaws = np.zeros((N, 2, 3)), np.zeros((N, 2))
        feet[every, stance_side, :2] = R[:, _P_STANCE]
        foot_yaws[every, stance_side] = R[:, _STANCE_YAW]
        swinging = R[:, _SWINGS] > 0
        rows = np.flatnonzero(swinging)
        if rows.size:  # swing_trajectory, on the phases' constants
            f, W, s = self.foot, R[rows], lam[rows, 0]
            along = swing_progress(s, f.swing_travel_end)
            feet[rows, moving[rows], :2] = W[:, _START] + along[..., None] * W[:, _TRAVEL]
            feet[rows, moving[rows], 2] = swing_height(  # from and to the ground's 0 m
                s, 0.0, 0.0, f.swing_height, f.swing_rise, f.swing_fall)
            foot_yaws[rows, moving[rows]] = W[:, _OTHER_YAW] + along * W[:, _TURN]
        rows = np.flatnonzero(~swinging)
        feet[rows, moving[rows], :2] = R[rows, _P_OTHER]
        foot_yaws[rows, moving[rows]] = R[rows, _OTHER_YAW]
        if feet_only:
            return FeetSample(state, stance_side, zmp, feet, foot_yaws)
        box = ((1 - lam[:, :, None]) * R[:, _BOX_FROM].reshape(N, 2, 2)
               + lam[:, :, None] * R[:, _BOX_TO].reshape(N, 2, 2))
        hip = R[:, _HIP].copy()  # standing between the feet; eq. (3) in a step:
        rows = np.flatnonzero(R[:, _SEGMENT] > 0)
        if rows.size:  # as lipm_hip_segment evaluates it
            H, tt = R[rows], times[rows, None]
            hip[rows] = H[:, _HIP] + (H[:, _A] * np.sinh((tt - H[:, _H_T0]) * self.omega)
                                      + H[:, _B] * np.sinh((tt - H[:, _H_TF]) * self.omega)
                                      ) / H[:, _DEN]
        leg_masses = 0.5 * (feet[:, :, :2] + hip[:, None, :])
        return GaitSample(times=times, state=state, step=step, stance_side=stance_side,
                          zmp=zmp, zmp_lower=box[:, 0], zmp_upper=box[:, 1], hip=hip,
                          feet=feet, foot_yaws=foot_yaws, leg_masses=leg_masses)

    def _constants_row(self, k: int) -> list[float]:
        """Phase ``k``'s constants (:meth:`_phase_constants`, its swing window) as one
        row of floats, in the columns named at the module's top (``_STATE`` to
        ``_TURN``); computed once per layout."""
        row = self._constant_rows.get(k)
        if row is not None:
            return row
        phase = self.phases[k]
        stance, moving, p_stance, p_other, hip, swing = self._phase_constants(k)
        t0, duration = self.swing_window(phase)  # (the ZMP and box stay in it)
        row = [float(phase.state), float(phase.step), float(stance), float(moving), t0,
               duration, *phase.zmp_from.tolist(), *phase.zmp_to.tolist(),
               *phase.box_from.ravel().tolist(), *phase.box_to.ravel().tolist()]
        if isinstance(hip, tuple):
            p_st, a, b, den, h0, hf = hip
            row += [1.0, *p_st.tolist(), *a.tolist(), *b.tolist(), float(den), h0, hf]
        else:
            row += [0.0, *hip.tolist(), *[0.0] * 7]
        row += [*p_stance.tolist(), phase.stance.yaw, *p_other.tolist(), phase.other.yaw]
        if swing is not None:
            start, travel, _, _, _, turn = swing  # (its heights: the ground's 0 m)
            row += [1.0, *start.tolist(), *travel.tolist(), turn]
        else:
            row += [0.0, *[0.0] * 5]
        self._constant_rows[k] = row
        return row


def _lift_off(phases: list[Phase], k: int) -> Footstep:
    """The other foot of the single support of phase ``k``'s step, the last one
    before ``k`` (where that step's swing foot lifted off)."""
    step = phases[k].step
    for i in range(k - 1, -1, -1):
        p = phases[i]
        if p.step == step and p.state is WalkState.SINGLE_SUPPORT:
            return p.other
    raise ModelDefinitionError(f"phase {k}'s step {step} has no single support")
