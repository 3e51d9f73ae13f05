"""The paper's Table 2 (Sect. 7.2, COMAN) beside ours, with the figures of Sect. 7.2.

``write_table2_report`` writes ``<out>/report.md``, ``report.html``, ``table2.csv``
and ``figures/`` from the latest complete runs of the Table 2 experiments
(``experiments/{disk,omni,push,push_phases,terrain}.toml``, each run as it is: no
``--set``, every model it declares, no trial errored; see :func:`is_complete`):

- Table 2: each row's metric for every model (the LIPM baseline, the paper's
  three-mass realization and the three-mass model with prescribed legs), ours and
  the paper's, each three-mass model's improvement over the LIPM in percent (for a
  success rate, in percentage points, as the paper's 100 for "failed" to
  "success"), and the search's resolution;
- pushes per direction, gait phase and support foot, terrain per tile size;
- falls per metre on the tiles, the hazard a crossing rate follows from, and
  each model's against the LIPM's (:mod:`harness.report.hazard`);
- each three-mass model against the LIPM trial by trial on the same tiles and
  pushes, with exact paired tests (:mod:`harness.report.paired`);
- the paper's underlying claim tested directly: per scenario, each model's ZMP
  prediction against the ZMP the ankle force/torque sensors measure, and on the
  very same motion the ZMP of eq. (4) (three masses) against the cart-table's
  (one mass);
- figures: feet and COM around the disk (Fig. 10b) and on the omnidirectional
  schedule (Fig. 11b), the COM velocity through the push ramp with the push
  windows (Fig. 12b), the COM height on the tiles (Fig. 13b), and the share of
  terrain trials still walking against the distance into the square (every seed).
"""

import math
import re
import shlex
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.log.provenance import ROOT
from harness.report import plots
from harness.report.experiment import damaged_blocks
from harness.report.pages import Block, fmt, write_blocks
from harness.report.paired import paired_outcomes, paired_signs, wilson_interval
from harness.report.runs import DamagedRunError, Run, all_trials, finished_runs
from harness.report.terrain import HAZARD_TEXT, HAZARD_TITLE, hazard_table, survival_blocks

BASELINE, PROPOSED, PRESCRIBED = "lipm", "three_mass", "three_mass_prescribed"
MODELS = (BASELINE, PROPOSED, PRESCRIBED)
#: The three-mass models, each compared with the baseline.
CHALLENGERS = (PROPOSED, PRESCRIBED)
#: The experiments Table 2 reads, in the order of the paper's rows.
EXPERIMENTS = ("disk", "omni", "push", "push_phases", "terrain")


@dataclass(frozen=True)
class Row:
    """One row of Table 2: where our value comes from and what the paper says.

    Attributes:
        key: Row name.
        experiment: The experiment it is read from.
        metric: The metric (a result's, or ``success_rate`` over a sweep).
        point: The sweep point's values the result must have (empty: the first).
        paper: The paper's values per model (None where it gives none).
        paper_improvement_pct: The paper's printed improvement [%].
    """

    key: str
    experiment: str
    metric: str
    point: dict
    paper: dict
    paper_improvement_pct: float


ROWS = (
    Row("disk", "disk", "max_step_length_m", {}, {BASELINE: 0.12, PROPOSED: 0.22}, 83.0),
    Row("omni", "omni", "max_scale_factor", {"scenario.part": "all"},
        {BASELINE: 1.03, PROPOSED: 1.16}, 13.0),
    Row("omni_last_segment", "omni", "max_scale_factor", {"scenario.part": "last"},
        {BASELINE: None, PROPOSED: None}, 13.0),
    Row("push", "push", "max_withstood_force_n", {}, {BASELINE: 100.0, PROPOSED: 150.0}, 50.0),
    Row("terrain", "terrain", "success_rate", {}, {BASELINE: 0.0, PROPOSED: 1.0}, 100.0),
)
#: The paper's values, for tables that name them by experiment.
TABLE2 = {row.key: {"metric": row.metric, **row.paper} for row in ROWS}


#: Where the Table 2 experiment files are, to tell a run of one as it is.
EXPERIMENTS_DIR = ROOT / "experiments"


def incomplete(run: Run) -> str | None:
    """Why a run of a Table 2 experiment is not a complete one, or None if it is.

    Complete: the experiment file as it is in ``experiments/`` (same text), with no
    ``--set`` overrides, every model, and no trial that errored.
    """
    found = re.search(r"^# overrides: (.*)$", run.toml_text, re.MULTILINE)
    if found:
        return f"run with --set {found.group(1).strip()}"
    file = EXPERIMENTS_DIR / f"{run.name}.toml"
    if file.is_file() and file.read_text() != run.toml_text:
        return f"its experiment.toml differs from {file}"
    if not set(MODELS) <= set(run.models):
        return f"models {', '.join(run.models)}, not all of {', '.join(MODELS)}"
    if run.metrics.get("trials_errored"):
        return f"{run.metrics['trials_errored']} trial(s) errored"
    return None


def latest_complete_runs(runs_root: Path, given: list[Run] = ()
                         ) -> tuple[dict[str, Run | None], list[str]]:
    """Per Table 2 experiment: the last given complete run, else the latest complete
    run under ``runs_root``, else None; and a note for each given run left out."""
    out: dict[str, Run | None] = {}
    notes = [f"{run.directory}: left out of Table 2, not a complete run ({why})"
             for run in given if run.name in EXPERIMENTS and (why := incomplete(run))]
    for name in EXPERIMENTS:
        chosen = [run for run in given if run.name == name and incomplete(run) is None]
        if not chosen:
            chosen = [next((run for run in map(_load, reversed(
                finished_runs(Path(runs_root) / name))) if run and not incomplete(run)), None)]
        out[name] = chosen[-1]
    return out, notes


def _load(directory: Path) -> Run | None:
    try:
        return Run.load(directory)
    except DamagedRunError:
        return None


def improvement(proposed: float | None, baseline: float | None, metric: str) -> float | None:
    """Relative gain in percent (in percentage points for a success rate)."""
    if proposed is None or baseline is None:
        return None
    if metric == "success_rate":
        return 100.0 * (proposed - baseline)
    return None if baseline == 0 else 100.0 * (proposed - baseline) / baseline


def _result(run: Run, model: str, point: dict) -> dict | None:
    matches = [r for r in run.results(model)
               if all(r["point"].get(k) == v for k, v in point.items())]
    return matches[0] if matches else None


def _value(run: Run | None, row: Row, model: str) -> tuple[Any, Any, bool]:
    """(value, resolution, capped) of a row for one model."""
    if run is None:
        return None, None, False
    if row.metric == "success_rate":
        trials = all_trials(run, model)
        if not trials:
            return None, None, False
        return float(np.mean([t["succeeded"] for t in trials])), None, False
    result = _result(run, model, row.point)
    if result is None:
        return None, None, False
    return (result.get(row.metric), result.get(f"{row.metric}_resolution"),
            bool(result.get(f"{row.metric}_capped")))


def table2(runs: dict[str, Run | None]) -> pd.DataFrame:
    """Table 2, ours beside the paper's (numbers; NaN where not run): a column per
    model, each three-mass model's improvement over the LIPM."""
    records = []
    for row in ROWS:
        run = runs.get(row.experiment)
        ours = {m: _value(run, row, m) for m in MODELS}
        record = {"row": row.key, "metric": row.metric,
                  **{m: ours[m][0] for m in MODELS}}
        for m in CHALLENGERS:
            record[f"{m}_improvement_pct"] = improvement(ours[m][0], ours[BASELINE][0],
                                                         row.metric)
        record.update({
            "resolution": next((ours[m][1] for m in MODELS if ours[m][1] is not None), None),
            "capped": ", ".join(m for m in MODELS if ours[m][2]) or None,
            "paper_lipm": row.paper[BASELINE], "paper_three_mass": row.paper[PROPOSED],
            "paper_improvement_pct": row.paper_improvement_pct,
            "run": str(run.directory) if run else None})
        records.append(record)
    numbers = (*MODELS, *(f"{m}_improvement_pct" for m in CHALLENGERS), "resolution",
               "paper_lipm", "paper_three_mass", "paper_improvement_pct")
    return pd.DataFrame(records).astype({c: float for c in numbers})


# --- per-trial data --------------------------------------------------------------------

def zmp_table(runs: dict[str, Run | None]) -> pd.DataFrame:
    """Per scenario and controller: mean RMS ZMP errors [mm] over every trial it ran.

    ``prediction``: the controller's model's ZMP for this instant, predicted one
    cycle earlier, against the ankle sensors' ZMP. ``eq4 (three-mass)`` and
    ``cart-table (LIPM)``: on the same trials' true motion, each model's ZMP
    equation against the sensors (so both equations are judged on one motion).
    """
    rows = []
    for name, run in runs.items():
        if run is None:
            continue
        for model in MODELS:
            trials = [t for t in all_trials(run, model) if "zmp_prediction_rms_error_m" in t]
            if not trials:
                continue

            def mean_mm(key: str, trials: list[dict] = trials) -> float:
                return 1e3 * float(np.mean([t[key] for t in trials]))

            rows.append({"scenario": name, "controller": model, "trials": len(trials),
                         "prediction_mm": mean_mm("zmp_prediction_rms_error_m"),
                         "eq4_three_mass_mm": mean_mm("zmp_model_rms_error_three_mass_m"),
                         "cart_table_lipm_mm": mean_mm("zmp_model_rms_error_lipm_m")})
    return pd.DataFrame(rows, columns=["scenario", "controller", "trials", "prediction_mm",
                                       "eq4_three_mass_mm", "cart_table_lipm_mm"])


def push_phase_table(run: Run | None) -> pd.DataFrame | None:
    """Largest withstood push [N] per direction, gait phase and support foot, per model.

    A lateral push is named by where it goes: towards the support foot's side or
    towards the swing foot's (on the left foot +y is towards the support side).
    """
    if run is None:
        return None
    rows = []
    for result in run.results(BASELINE):
        point = result["point"]
        axis, stance = point.get("scenario.push.direction"), point.get("scenario.push.stance")
        for metric, sign in (("max_force_positive_n", 1), ("max_force_negative_n", -1)):
            if metric not in result:
                continue
            if axis == "x":
                label = "forward (+x)" if sign > 0 else "backward (-x)"
            else:
                left = (sign > 0) == (stance == "left")
                label = f"{'+y' if sign > 0 else '-y'}, towards the " + (
                    "support side" if left else "swing side")
            values = {m: _magnitude((_result(run, m, point) or {}).get(metric))
                      for m in MODELS}
            rows.append({"direction": label, "phase": point.get("scenario.push.phase"),
                         "support_foot": stance, **{f"{m}_n": values[m] for m in MODELS},
                         **{f"{m}_improvement_pct": improvement(values[m], values[BASELINE],
                                                                metric)
                            for m in CHALLENGERS},
                         "resolution_n": result.get(f"{metric}_resolution")})
    return pd.DataFrame(rows) if rows else None


def failure_table(runs: dict[str, Run | None]) -> pd.DataFrame | None:
    """Per searched row and model, the first trial beyond the limit: how it failed.

    Each search's first failure (``<metric>_first_failure``), with what went
    first: the fall's reason and time, cycles where the IK clipped a joint (a
    target out of reach), the largest joint torque (the actuators saturate at
    50 N m), the largest ZMP excursion outside the support polygon, and for the
    disk how many laps it swept and how far from its start it ended.
    """
    rows = []
    for row in ROWS:
        run = runs.get(row.experiment)
        if run is None or row.metric == "success_rate" or not run.resolved.get("search"):
            continue
        for model in MODELS:
            result = _result(run, model, row.point) or {}
            t = result.get(f"{row.metric}_first_failure")
            if not t:
                continue
            rows.append({"row": row.key, "controller": model, "value": t["value"],
                         "fall_reason": t.get("fall_reason") or "no fall",
                         "stopped_s": t.get("duration_s"),
                         "laps": t.get("laps"),
                         "ik_clipped_cycles": t.get("ik_clipped_cycles"),
                         "peak_torque_nm": t.get("peak_joint_torque_nm"),
                         "zmp_outside_max_m": t.get("zmp_max_violation_m"),
                         "loop_closure_error_m": t.get("loop_closure_error_m")})
    return pd.DataFrame(rows).dropna(axis=1, how="all") if rows else None


def _magnitude(value: float | None) -> float | None:
    return None if value is None else abs(value)


#: The fall diagnosis (``walking.robot.failure``) counted in the terrain table.
FAILURE_FLAGS = ("edge_contact", "slip", "torque_saturation")
FALL_DIRECTIONS = ("forward", "backward", "left", "right")


def terrain_table(run: Run | None) -> pd.DataFrame | None:
    """Per tile size and model: success rate (and its Wilson 95 % interval), mean
    distance covered before a fall, the trials that ended standing short of the
    far edge (no fall, no crossing: the plan ran out first), and the failure
    modes of its falls (``falls``: how many; the foot that carried the robot as its
    fall began, ``left / right / both``; which way the waist leaned then; how many
    began with a sole on an edge, a slipping foot, a joint at its torque limit)."""
    if run is None:
        return None
    rows, trials = [], {}
    for aggregate in run.metrics.get("aggregates", []):
        tile, model = aggregate["point"].get("scenario.terrain.tile_m"), aggregate["model"]
        if model not in trials:  # each model's trials read once, not once per tile size
            trials[model] = all_trials(run, model)
        here = [t for t in trials[model] if t["point"].get("scenario.terrain.tile_m") == tile]
        falls = [t for t in here if t.get("fell")]
        feet = [t.get("fall_foot") for t in falls]
        ways = [t.get("fall_direction") for t in falls]
        low, high = wilson_interval(round(aggregate["success_rate"] * aggregate["trials"]),
                                    aggregate["trials"])
        row = {"tile_m": tile, "controller": aggregate["model"], "trials": aggregate["trials"],
               "success_rate": aggregate["success_rate"],
               "success 95 % interval": f"{low:.2f}-{high:.2f}",
               "distance_before_fall_m": aggregate.get("distance_before_fall_m_mean"),
               "falls": len(falls),
               "ended standing": sum(not t.get("fell") and not t.get("succeeded")
                                     for t in here),
               "fall foot (left / right / both)": " / ".join(
                   str(feet.count(side)) for side in ("left", "right", "both")),
               "fall direction (forward / backward / left / right)": " / ".join(
                   str(ways.count(way)) for way in FALL_DIRECTIONS)}
        row.update({flag.replace("_", " "): sum(bool(t.get(f"fall_{flag}")) for t in falls)
                    for flag in FAILURE_FLAGS})
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["tile_m", "controller"]) if rows else None


def _paired_row(comparison: str, model: str, a: list[dict], b: list[dict],
                value: str, success: bool) -> dict:
    """One challenger against the baseline on paired trials (``a``: the baseline's)."""
    row = {"comparison": comparison, "controller": model, "pairs": len(a)}
    if success:
        s = paired_outcomes([t["succeeded"] for t in a], [t["succeeded"] for t in b])
        row["success: both / only it / only lipm / neither"] = (
            f"{s.both} / {s.only_b} / {s.only_a} / {s.neither}")
        row["success_p"] = s.p_value
    v = paired_signs([t[value] for t in a], [t[value] for t in b])
    row.update({"value": value,
                "it higher / lower / tied": f"{v.b_higher} / {v.b_lower} / {v.ties}",
                "value_p": v.p_value, "median_difference": v.median_difference})
    return row


def paired_table(runs: dict[str, Run | None]) -> pd.DataFrame | None:
    """Each three-mass model against the LIPM on the very same trials
    (:mod:`harness.report.paired`): per terrain tile size and over all of them,
    successes in pairs with the exact McNemar test, and the distance before a fall
    with the sign test; per push cell (direction, phase, support foot) the largest
    withstood push with the sign test."""
    rows = []
    terrain = runs.get("terrain")
    if terrain is not None:
        trials = {m: {tuple(sorted(t["point"].items())): t for t in all_trials(terrain, m)
                      if "distance_before_fall_m" in t} for m in MODELS}
        tiles = sorted({dict(k).get("scenario.terrain.tile_m") for k in trials[BASELINE]})
        for model in CHALLENGERS:
            keys = sorted(set(trials[BASELINE]) & set(trials[model]))
            for tile in [*tiles, None]:
                chosen = [k for k in keys
                          if tile is None or dict(k).get("scenario.terrain.tile_m") == tile]
                if chosen:
                    rows.append(_paired_row(
                        f"terrain, {'all tiles' if tile is None else f'{tile:g} m tiles'}",
                        model, [trials[BASELINE][k] for k in chosen],
                        [trials[model][k] for k in chosen], "distance_before_fall_m", True))
    phases = push_phase_table(runs.get("push_phases"))
    if phases is not None:
        for model in CHALLENGERS:
            both = phases.dropna(subset=[f"{BASELINE}_n", f"{model}_n"])
            if len(both):
                rows.append(_paired_row(
                    "push cells (direction, phase, foot)", model,
                    [{"max_withstood_n": v} for v in both[f"{BASELINE}_n"]],
                    [{"max_withstood_n": v} for v in both[f"{model}_n"]],
                    "max_withstood_n", False))
    return pd.DataFrame(rows) if rows else None


# --- figures ---------------------------------------------------------------------------

def _robot(run: Run, path: str) -> pd.DataFrame | None:
    """A humanoid trial's /robot messages (None without the topic, or if the log is
    damaged: then noted in ``run.damaged``)."""
    robot = run.trial_log(path, "/robot")
    return robot if robot is not None and len(robot) else None


def _largest_success(run: Run, model: str, point: dict) -> dict | None:
    trials = [t for t in all_trials(run, model) if t["succeeded"] and t["value"] is not None
              and all(t["point"].get(k) == v for k, v in point.items())]
    return max(trials, key=lambda t: abs(t["value"])) if trials else None


def plane_paths(run: Run, point: dict) -> tuple[dict[str, plots.PlanePath], str]:
    """Each model's largest successful trial of a search: true feet and COM (world)."""
    paths, labels = {}, []
    for model in MODELS:
        trial = _largest_success(run, model, point)
        robot = None if trial is None else _robot(run, trial["path"])
        if robot is None:
            continue
        com = np.array(robot["true_com"].tolist())[:, :2]
        soles = np.array(robot["sole_positions"].tolist())  # (n, 2, 3) world
        label = f"{model} at {trial['value']:g}"
        paths[label] = plots.PlanePath(com, footprints(soles))
        labels.append(f"{model} `{trial['path']}`")
    return paths, "; ".join(labels)


def footprints(soles: np.ndarray, height_m: float = 0.003, still_m: float = 0.002
               ) -> np.ndarray:
    """Where each foot stood: mean sole position of every run of samples with that
    foot down and still; shape (k, 3): x, y [m] and the side (0 left, 1 right)."""
    out = []
    for side in (0, 1):
        p = soles[:, side]
        ground = np.minimum.accumulate(p[::-1, 2])[::-1]  # the lowest it gets after
        speed = np.r_[np.inf, np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1)]
        down = (p[:, 2] - ground < height_m) & (speed < still_m)
        edges = np.flatnonzero(np.diff(np.r_[0, down.astype(int), 0]))
        for start, end in zip(edges[::2], edges[1::2], strict=True):
            out.append([*p[start:end, :2].mean(axis=0), side])
    return np.array(out).reshape(-1, 3)


def figure_blocks(runs: dict[str, Run | None], figures: Path) -> list[Block]:
    """The figures of Sect. 7.2 from the runs there are."""
    blocks: list[Block] = []
    disk = runs.get("disk")
    if disk is not None:
        paths, used = plane_paths(disk, {})
        first = next(iter(disk.done()), {}).get("path")
        config = None if first is None else disk.trial_json(first, "trial.json")
        setup = None if config is None else disk.trial_log(first, "/robot/setup")
        if paths and setup is not None and len(setup):
            s = config["scenario"]
            feet = np.array(setup["footsteps"].iloc[0], dtype=float)[:2, :2]
            center = feet.mean(axis=0) + np.array([0.0, s["center_distance_m"]])
            circles = [plots.Circle2D(center, s["disk_radius_m"], "disk", True),
                       plots.Circle2D(center, s["keep_distance_m"], "2 m from the centre", False)]
            blocks.append(("figure", plots.plot_paths(paths, figures / "disk.png", circles),
                           "Walking around the disk: true footprints and COM of each model's "
                           f"largest successful step length (cf. Fig. 10b); {used}"))
    omni = runs.get("omni")
    if omni is not None:
        paths, used = plane_paths(omni, {"scenario.part": "all"})
        if paths:
            blocks.append(("figure", plots.plot_paths(paths, figures / "omni.png"),
                           "Omnidirectional schedule: true footprints and COM at each model's "
                           f"largest successful scale factor (cf. Fig. 11b); {used}"))
    push = runs.get("push")
    if push is not None:
        curves, windows = [], []
        for model in MODELS:
            trials = all_trials(push, model)
            robot = _robot(push, trials[0]["path"]) if trials else None
            if robot is None:
                continue
            force = np.array(robot["push_force"].tolist())
            t = robot["log_time_s"].to_numpy(dtype=float)
            curves.append(plots.PushCurve(model, trials[0].get("max_withstood_force_n") or 0.0,
                                          bool(trials[0]["fell"]), t,
                                          np.array(robot["true_com_velocity"].tolist())[:, 0]))
            found = push_windows(t, force[:, 0])
            windows = found if len(found) > len(windows) else windows  # the longest trial's
        if curves:
            blocks.append(("figure", plots.plot_push_ramp(curves, windows, figures / "push.png"),
                           "Push ramp: COM velocity along x, pushes shaded with their force "
                           "(cf. Fig. 12b); the legend gives each model's largest withstood push"))
    terrain = runs.get("terrain")
    if terrain is not None:
        heights: dict[float, dict[str, plots.HeightCurve]] = {}
        for model in MODELS:
            for trial in all_trials(terrain, model):
                point = trial["point"]
                tile = point.get("scenario.terrain.tile_m")
                if point.get("seed", 0) != 0 or model in heights.get(tile, {}):
                    continue
                robot = _robot(terrain, trial["path"])
                if robot is not None:
                    com = np.array(robot["true_com"].tolist())
                    heights.setdefault(tile, {})[model] = plots.HeightCurve(
                        com[:, 0], com[:, 2], bool(trial["fell"]))
        if heights:
            blocks.append(("figure", plots.plot_heights(heights, figures / "terrain.png"),
                           "Uneven terrain, seed 0: COM height against distance for each tile "
                           "size, fall marked by a cross (cf. Fig. 13b)"))
        blocks += survival_blocks(terrain, figures, MODELS)
    return blocks


def push_windows(t: np.ndarray, force: np.ndarray) -> list[tuple[float, float, float]]:
    """(start [s], end [s], force [N]) of each push in a sampled force signal."""
    on = np.abs(force) > 1e-9
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    return [(float(t[a]), float(t[min(b, len(t) - 1)]), float(np.abs(force[a:b]).max()))
            for a, b in zip(edges[::2], edges[1::2], strict=True)]


# --- the report ------------------------------------------------------------------------

def _shown(table: pd.DataFrame, index: str) -> pd.DataFrame:
    return table.set_index(index).map(fmt)


def write_table2_report(runs: dict[str, Run | None], out: Path) -> Path:
    """Write ``out/report.md``, ``report.html``, ``table2.csv``, ``figures/``."""
    out = Path(out)
    for stale in (out / "figures").glob("*.png"):
        stale.unlink()
    table = table2(runs)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "table2.csv", index=False)
    blocks: list[Block] = [
        ("h1", "Table 2: humanoid results, LIPM vs three-mass"),
        ("p", "The paper's Table 2 (Sect. 7.2, COMAN) beside ours, one column per model: "
              "lipm (the baseline), three_mass (the paper's realization: the MPC also "
              "places the swing foot inside eq. (11)'s box) and three_mass_prescribed "
              "(the legs as known inputs, the torso the only decision: it differs from "
              "the LIPM by the model alone). <model>_improvement = (model - lipm) / lipm "
              "in percent; for a success rate the difference in percentage points (the "
              "paper's 100 for failed to success). resolution: the search's final "
              "bracket; capped: the search's upper end succeeded, so the true limit is "
              "higher. The paper gives the last omnidirectional segment's gain (13 %), "
              "not its factors. — where undefined or not run."),
        ("table", _shown(table.drop(columns="run"), "row")),
        *_verdict(table), *_push_detail(runs.get("push"))]
    blocks += _table_section(
        "Pushes per direction, gait phase and support foot",
        push_phase_table(runs.get("push_phases")), "direction",
        "The largest single 100 ms push at the waist withstood while walking "
        "in place, by bisection (experiments/push_phases.toml), at the "
        "start of a single support, its middle or the start of a double "
        "support, on either support foot (in double support: the foot "
        "that carried the single support before). The ramp above pushes "
        "forward 42 % into a single support on the left foot.")
    blocks += _table_section(
        "How the searches' first failures failed",
        failure_table(runs), "row",
        "For each search, the smallest value that failed: fall reason "
        "(waist_low: the waist sank below 60 % of its height; tilt), when, "
        "IK clipping (a target out of the legs' reach), the largest joint "
        "torque (limit 50 N m) and ZMP excursion.")
    blocks += _table_section(
        "Terrain per tile size",
        terrain_table(runs.get("terrain")), "tile_m",
        "Success: the COM left the square's far edge with no fall; a trial "
        "that neither fell nor crossed ended standing (its plan ran out). Each "
        "fall's diagnosis, over the half second before its onset (the waist "
        "tilting past 0.14 rad): the foot that carried most of the weight, "
        "a foot carrying most of it with its centre of pressure on its "
        "sole's border (edge contact), a loaded foot sliding at its centre "
        "of pressure, a joint at its torque limit "
        "(walking/robot/failure.py).")
    terrain = runs.get("terrain")
    blocks += _table_section(HAZARD_TITLE, None if terrain is None else
                             hazard_table(terrain, MODELS), "tiles", HAZARD_TEXT)
    blocks += _table_section(
        "Paired with the LIPM on identical trials",
        paired_table(runs), "comparison",
        "Every model ran the same trials (tiles, seeds, pushes), so each "
        "three-mass model is compared with the LIPM trial by trial. "
        "Successes: the pairs where both, only the three-mass model, only "
        "the LIPM or neither crossed; success_p, the exact McNemar test "
        "(two-sided) of equal success on the pairs where only one "
        "crossed. Values (distance before a fall [m], largest withstood "
        "push [N]): how many pairs the three-mass model's is higher, "
        "lower or equal; value_p, the exact sign test on the unequal "
        "pairs; the median of (three-mass - LIPM). A p-value above 0.05 "
        "says these trials cannot tell the models apart "
        "(harness/report/paired.py).")
    blocks += _table_section(
        "ZMP prediction against the ankle force/torque sensors",
        zmp_table(runs), "scenario",
        "The paper's underlying claim, tested directly: RMS error [mm], "
        "mean over every trial each controller ran. prediction: the "
        "controller's model's ZMP for an instant, predicted one cycle "
        "before, against the sensors' ZMP then. eq4 and cart_table: on the "
        "same trials' true motion, the three-mass ZMP (eq. (4), legs and "
        "torso) and the one-mass cart-table ZMP (whole-body COM) against the "
        "sensors: one motion, two equations.")
    figures = figure_blocks(runs, out / "figures")
    if figures:
        blocks += [("h2", "Figures"), *figures]
    missing = [name for name in EXPERIMENTS if runs.get(name) is None]
    if missing:
        blocks += [("h2", "Missing experiments"),
                   ("p", "No complete run yet (the experiment file as it is, no --set, "
                         "every model, no trial errored) for: "
                         + ", ".join(f"`{name}`" for name in missing) + ". Run them with:"),
                   ("pre", table2_command(missing))]
    damaged = {k: v for run in runs.values() if run is not None for k, v in run.damaged.items()}
    blocks += damaged_blocks(damaged)
    used = [f"{name}: `{run.directory}`" for name, run in runs.items() if run is not None]
    if used:
        blocks += [("h2", "Runs"), ("p", "; ".join(used) + ".")]
    return write_blocks(blocks, out)


def _table_section(title: str, table: pd.DataFrame | None, index: str, text: str
                   ) -> list[Block]:
    """A report section: a heading, what the table shows, the table (none when the
    table is missing or empty)."""
    if table is None or not len(table):
        return []
    return [("h2", title), ("p", text), ("table", table.map(fmt).set_index(index))]


def _push_detail(run: Run | None) -> list[Block]:
    """The ramp's largest withstood push as impulse and velocity change, per model."""
    if run is None:
        return []
    parts = []
    for model in MODELS:
        r = _result(run, model, {}) or {}
        if r.get("max_withstood_force_n") is not None:
            parts.append(f"{model} {fmt(r['max_withstood_force_n'])} N = "
                         f"{fmt(r.get('max_withstood_impulse_ns'))} N s = "
                         f"{fmt(r.get('max_withstood_velocity_change_mps'))} m/s "
                         f"(fell after {fmt(r.get('fall_push_force_n'))} N)")
    return [("p", "Push ramp, largest withstood push: " + "; ".join(parts) + ".")] if parts else []


def _verdict(table: pd.DataFrame) -> list[Block]:
    """Where each three-mass model beats the baseline, and where it does not."""
    parts = []
    for model in CHALLENGERS:
        rows = table.dropna(subset=[BASELINE, model])
        if not len(rows):
            continue
        values = [(r["row"], r[model], r[BASELINE]) for _, r in rows.iterrows()]
        equal = [k for k, a, b in values if math.isclose(a, b)]
        better = [k for k, a, b in values if a > b and k not in equal]
        worse = [k for k, a, b in values if a < b and k not in equal]
        parts.append(f"{model} better than the LIPM: {', '.join(better) or 'none'}; "
                     f"worse: {', '.join(worse) or 'none'}"
                     + (f"; equal: {', '.join(equal)}" if equal else ""))
    if not parts:
        return []
    return [("p", "On our robot: " + ". ".join(parts) + ". The README discusses why.")]


def table2_command(names: list[str] | tuple[str, ...] = EXPERIMENTS) -> str:
    """The one command that runs Table 2's experiments (every model, both cores)."""
    return shlex.join(["tmh", "run", *(f"experiments/{name}.toml" for name in names)])
