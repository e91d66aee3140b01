"""Trajectory reports: the scenario x controller table and Figs. 10-13's panels.

The table gives, per scenario and controller, the median over seeds with the range [min, max] of
each run's metrics (:func:`~harness.trajectory.summary.run_summary`).
"""

from __future__ import annotations

import dataclasses
import io
import math
from pathlib import Path

import numpy as np
import pandas as pd

from harness.report import figures, leaderboard
from harness.trajectory import canonical
from harness.trajectory.canonical import Dataset
from harness.trajectory import experiment as experiments
from harness.trajectory.experiment import TrajectoryExperiment
from harness.trajectory.summary import TIGHT_GAP, holding


def summary_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Per scenario x controller: median, min and max over seeds of every metric, plus counts."""
    ok = runs[runs["status"] == "ok"]
    if ok.empty:
        return pd.DataFrame(columns=["scenario_label", "label"])
    metrics = pd.DataFrame(list(ok["summary"]), index=ok.index)
    frame = pd.concat([ok[["scenario_label", "label"]], metrics], axis=1)
    grouped = frame.groupby(["scenario_label", "label"], sort=False)
    table = grouped.median(numeric_only=True).add_suffix("")
    low, high = grouped.min(numeric_only=True), grouped.max(numeric_only=True)
    table = table.join(low.add_suffix("_min")).join(high.add_suffix("_max"))
    table["runs"] = grouped.size()
    table["collisions_total"] = grouped["collisions"].sum()
    if "end_branch_deg" in frame:
        table["end_branch"] = grouped["end_branch_deg"].agg(_branches)
    failed = runs[runs["status"] != "ok"].groupby(["scenario_label", "label"]).size()
    table["failed"] = failed.reindex(table.index).fillna(0).astype(int)
    return table.reset_index()


def _branches(ends: pd.Series) -> str:
    """How many seeds end at each branch: ``0°: 1, 180°: 2`` (``none`` for neither)."""
    counts = ends.fillna(-1).value_counts()
    names = {0.0: "0°", 180.0: "180°", -1: "none"}
    return ", ".join(f"{names[b]}: {int(counts[b])}" for b in (0.0, 180.0, -1) if b in counts)


def with_holding(exp: TrajectoryExperiment, dataset: Dataset) -> pd.DataFrame:
    """The runs, each finished run's summary with :func:`~harness.trajectory.summary.holding` of its series
    (the posture's optimum from its scenario), from a store or canonical data alike."""
    optimum = {sc.label: sc.build().optimum_deg for sc in exp.scenarios}
    runs = dataset.runs.copy()
    runs["summary"] = [None if summary is None else
                       {**summary, **holding(dataset.series[i]["t_s"], dataset.series[i]["delta_deg"], optimum[label])}
                       for i, summary, label in zip(runs.index, runs["summary"], runs["scenario_label"])]
    return runs


def _fmt(value, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if isinstance(value, float) and math.isinf(value):
        return "∞"
    if value != 0 and (abs(value) >= 1e5 or abs(value) < 10 ** -digits):
        return f"{value:.1e}"
    return f"{value:.{digits}f}"


def _cell(row, name: str, digits: int = 2) -> str:
    """Median, with [min, max] when the seeds differ."""
    mid, low, high = row[name], row[f"{name}_min"], row[f"{name}_max"]
    if row["runs"] > 1 and not (low == high or (math.isnan(low) and math.isnan(high))):
        return f"{_fmt(mid, digits)} [{_fmt(low, digits)}, {_fmt(high, digits)}]"
    return _fmt(mid, digits)


TABLE_COLUMNS = (
    ("runs", "runs", None), ("formation_s", "form (s)", 0), ("optimum_s", "δ→opt (s)", 0),
    ("held_share", "held", 2), ("end_branch", "branch at end", "text"),
    ("error_0", "e(0) m", 2), ("error_77", "e(77 s) m", 2), ("error_200", "e(200 s) m", 3),
    ("error_end", "e(end) m", 3), ("reduction_77", "e0/e77", 1), ("reduction_200", "e0/e200", 1),
    ("min_clearance_m", "min clearance m", 0), ("collisions_total", "collisions", None),
    ("gap_median", "gap median", 3), ("gap_p95", "gap p95", 3), ("gap_share_1e-6", "gap ≤ 1e-6", 2),
    ("objective_ratio", "ΣJ/ΣJ_IPOPT", 3),
    ("reference_success_rate", "IPOPT ok", 3), ("evaluations_median", "evals/step", 0),
    ("success_rate", "solver success", 3),
)
#: What the run of the data measured (timings.md): it changes from machine to machine and run to run.
TIMING_COLUMNS = (
    ("runs", "runs", None), ("solve_median_ms", "solve median ms", 2), ("solve_p95_ms", "solve p95 ms", 2),
    ("time_ratio", "time/IPOPT", 1),
)


def markdown_table(table: pd.DataFrame, scenario_label: str, columns=TABLE_COLUMNS) -> str:
    """One scenario's rows; a column the table lacks (the holding metrics, without the series) is left out."""
    rows = table[table["scenario_label"] == scenario_label]
    columns = [c for c in columns if c[0] in table.columns]
    out = io.StringIO()
    out.write("| controller | " + " | ".join(title for _, title, _ in columns) + " |\n")
    out.write("|---|" + "---:|" * len(columns) + "\n")
    for _, row in rows.iterrows():
        cells = []
        for name, _, digits in columns:
            cells.append(str(int(row[name])) if digits is None else str(row[name]) if digits == "text"
                         else _cell(row, name, digits))
        out.write(f"| {row['label']} | " + " | ".join(cells) + " |\n")
    return out.getvalue()


# -- figures ---------------------------------------------------------------------------------


DASHES = ("-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1)), (0, (1, 1)), (0, (8, 2)))


def _styles(labels) -> dict:
    """A colour and a dash per controller, so coinciding paths stay visible."""
    import seaborn as sns

    colours = sns.color_palette("tab10", len(labels))
    return {label: dict(color=colours[i], ls=DASHES[i % len(DASHES)]) for i, label in enumerate(labels)}


def _band(ax, t, values, style, label=None, lw=1.4, band=True):
    """Median over seeds, with the min-max band (rasterised in the SVG: 20 seeds make large paths)."""
    values = np.asarray(values)
    ax.plot(t, np.median(values, axis=0), lw=lw, label=label, **style)
    if band and len(values) > 1:
        ax.fill_between(t, values.min(axis=0), values.max(axis=0), color=style["color"], alpha=0.15, lw=0,
                        rasterized=True)


def _posture(ax, scenario, runs, colours):
    from matplotlib.patches import Ellipse as EllipsePatch
    from matplotlib.patches import Rectangle as RectanglePatch

    from problems.trajectory.scenarios import ZONES

    zone_style = dict(color="0.35", alpha=0.5, lw=0)
    for zone in scenario.hazards.ellipses:
        ax.add_patch(EllipsePatch(np.array(zone.centre) / 1000, 2 * zone.semi_x / 1000, 2 * zone.semi_y / 1000,
                                  **zone_style))
    for zone in scenario.hazards.rectangles:
        (cx, cy), (hx, hy) = zone.centre, zone.half
        ax.add_patch(RectanglePatch(((cx - hx) / 1000, (cy - hy) / 1000), 2 * hx / 1000, 2 * hy / 1000, **zone_style))
    for n in scenario.zone_numbers:
        ax.annotate(str(n), np.array(ZONES[n].centre) / 1000, ha="center", va="center", fontsize=8, color="w")
    for label, group in runs:
        for i, s in enumerate(group):
            xy = s["state"][:, :2] / 1000
            ax.plot(xy[:, 0], xy[:, 1], lw=0.8 if len(group) > 1 else 1.4, alpha=0.6 if len(group) > 1 else 1.0,
                    label=label if i == 0 else None, rasterized=len(group) > 1, **colours[label])
    ax.plot(*np.array(scenario.platform[:2]) / 1000, "s", color="k", ms=6, label="cooperative platform")
    ax.plot(*np.array(scenario.start) / 1000, "o", color="k", ms=5, mfc="w", label="UAV start")
    ax.axvline(0, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel("x east (km)")
    ax.set_ylabel("y north (km)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"(a) overall posture (target at y = {scenario.target.start[1] / 1000:g} km, north)")


def scenario_figure(scenario, runs: list[tuple[str, list[dict]]], folder: Path, stem: str) -> list[Path]:
    """Figs. 10-13's four panels for one scenario; writes ``folder/stem``.png and .svg."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = _styles([label for label, _ in runs])
    fig = plt.figure(figsize=(13, 10))
    grid = fig.add_gridspec(2, 2)
    ax_posture, ax_delta, ax_error = (fig.add_subplot(grid[i, j]) for i, j in ((0, 0), (0, 1), (1, 0)))
    cell = grid[1, 1].subgridspec(2, 1, hspace=0.08)
    ax_v = fig.add_subplot(cell[0])
    ax_omega = fig.add_subplot(cell[1], sharex=ax_v)
    _posture(ax_posture, scenario, runs, styles)
    for label, group in runs:
        t, style = group[0]["t_s"], styles[label]
        for i, s in enumerate(group):  # every seed: seeds on different branches have no meaningful median
            ax_delta.plot(t, np.abs(s["delta_deg"]), lw=0.8 if len(group) > 1 else 1.4, alpha=0.5 if len(group) > 1
                          else 1.0, label=label if i == 0 else None, rasterized=len(group) > 1, **style)
        _band(ax_error, t, [s["error_m"] for s in group], style, label)
        _band(ax_v, t, [s["state"][:, 3] for s in group], style, label, band=False)
        _band(ax_omega, t, [np.degrees(s["state"][:, 4]) for s in group], style, band=False)
        _band(ax_v, t[:-1], [s["control"][:, 0] for s in group], dict(style, ls=":"), lw=0.7, band=False)
        _band(ax_omega, t[:-1], [np.degrees(s["control"][:, 1]) for s in group], dict(style, ls=":"), lw=0.7,
              band=False)
    ax_delta.set_title("(b) line-of-sight angle |δ|, every seed (0 and 180°: collinear)")
    ax_delta.set_ylabel("|δ| (deg)")
    ax_delta.set_yticks(np.arange(0, 181, 30))
    ax_error.set_title("(c) tracking error (median over seeds, band: min-max)")
    ax_error.set_ylabel("error (m)")
    ax_v.set_title("(d) state and control (medians): v, ω (lines) and u_v, u_ω (dotted)")
    ax_v.set_ylabel("v, u_v (m/s)")
    ax_omega.set_ylabel("ω, u_ω (deg/s)")
    ax_v.tick_params(labelbottom=False)
    for ax in (ax_delta, ax_error, ax_omega):
        ax.set_xlabel("t (s)")
    for ax in (ax_delta, ax_error, ax_v, ax_omega):
        ax.grid(alpha=0.3)
    ax_posture.legend(fontsize=8, loc="best")
    ax_error.legend(fontsize=8)
    fig.suptitle(scenario.title)
    fig.tight_layout()
    written = figures.save(fig, folder, stem)
    plt.close(fig)
    return written


# -- the report -----------------------------------------------------------------------------


NOTES = """
## Decisions (SPEC-trajectory.md, and ours where it is silent)

- Model: Eqs. (1)-(4), Table 4 (v0 100 m/s, v_max 10 m/s, ω_max 20 °/s, τ 0.8 s); Ts = 1 s,
  altitude 3500 m. With τ < Ts, Euler's speed and turn-rate updates overshoot (v_{k+1} = 1.25 u − 0.25 v_k).
- Target 80 km north of the platform (Table 4 prints [0, 0, 80000]); 5 m/s north in postures 3-4.
- Tracking error: Eq. (53), e = α_se · r_t,xy · |sin δ| with α_se = 0.08° (posture 1 starts at 49.95 m,
  the paper 50.51 m; posture 2 starts at 49.95 m too, where the paper reports 36.88 m: by symmetry of
  Eq. 53 the two starts have the same error). With one common α_se, Eqs. (49)-(50) reduce to
  α_se·|p_c − p_t|, independent of the UAV; Eq. (53) is the form that carries the paper's conclusion.
- Horizon Np = 10; decision = the 10 controls mapped to [−1, 1]; cost Σ_{j=1..Np} (‖e‖ + Σ O) over the
  predicted states (the constant j = 0 terms left out).
- Hazards: signed distance to the boundary (ellipses: first-order distance, exact sign; rectangles:
  exact); O(s) = ((m² − s²)/s²)² for 0 < s ≤ m, m = 500 m, continued below a floor by its Taylor
  expansion (metaheuristics: floor 5 m, O = 1e8; exact solvers: floor = s_min = 50 m plus the hard
  constraint s ≥ 50 m).
- Warm start: the previous plan shifted by one stage. Metaheuristics: as the line at the top says,
  evaluated first (the default), so the plan applied is the best of it and everything the optimizer
  evaluated, or injected as the first individual of the initial population. IPOPT: primal (controls and rolled-out states)
  and dual (multipliers) shifted, `warm_start_init_point`; a failed warm solve is retried cold.
- Both zero-error branches count as the configuration (|δ| → 0 behind the platform, 180° between
  platform and target); δ→opt is the posture's own branch. Flying over the platform switches branch,
  and the error spikes briefly there (Eq. 53 is 0/0 over the platform; |a| is regularised by 1 m).
- Posture 4's zones 7 and 8 sit on the collinear line x = 0 north of the start (zone 7's east face is
  x = 0), posture 3's zones 3 and 4 on it south of the start: a controller that turns north in
  posture 4 (the metaheuristics, SCP) must leave the line to pass them, one that turns south (IPOPT)
  never meets them.
- Time per step of a metaheuristic: the lockstep batch's wall time divided by its seeds. The times in
  timings.md were taken during the experiment (two worker processes on a shared two-core machine);
  compare them within a table, and see `tests/benchmarks/test_speed_trajectory.py` for isolated ones.
- Optimality gap: J − J_IPOPT per step, both scored with the exact cost, on the very state the
  controller visited; IPOPT's value there is the better of its own warm-started solve (what IPOPT-NMPC
  would do in that place) and a solve started from the controller's plan, over converged solves.
  With `reference_every = k` IPOPT solves the states of steps 0, k, 2k, ... only (its own warm start
  then shifted by k stages); the closed loops are the same, only the steps the gap is taken on change.
"""

#: The issue's targets: postures where |delta| must reach the optimum before 200 s, and the error
#: reduction factor each posture must reach (posture 1: 4x by 77 s, posture 2: 10x by 200 s).
TARGETS = {"posture1": ("reduction_77", 4.0), "posture2": ("reduction_200", 10.0)}


def checks(table: pd.DataFrame) -> str:
    """The issue's numbers, checked on every controller (worst seed)."""
    lines = [f"- collisions, all scenarios and controllers: {int(table['collisions_total'].sum())}"]
    for scenario, (column, factor) in TARGETS.items():
        rows = table[table["scenario_label"] == scenario]
        if rows.empty:
            continue
        late = rows[~(rows["optimum_s_max"] < 200)]["label"].tolist()
        lines.append(f"- {scenario}: |δ| within 2° of the optimum before 200 s for every seed of every controller: "
                     + ("yes" if not late else f"no ({', '.join(late)})")
                     + f"; worst seed's {column.replace('reduction_', 'e0/e')}: "
                     + ", ".join(f"{r['label']} {_fmt(r[column + '_min'], 1)}" for _, r in rows.iterrows())
                     + f" (target ≥ {factor:g})")
    return "\n".join(lines) + "\n"


WARM_START_TEXT = {
    "evaluate": "each step's metaheuristic first evaluates the previous plan shifted by one stage, which joins "
                "the record (the plan applied is the best of it and everything the optimizer evaluated) but not "
                "the population; `warm_start = \"inject\"` (`--warm-start inject`) puts it in the population instead.",
    "inject": "the previous plan shifted by one stage is the first individual of each step's initial population "
              "(FOA, which cannot take starting points, evaluates it first instead).",
}


def _groups(exp: TrajectoryExperiment, dataset: Dataset, label: str) -> list[tuple[str, list[dict]]]:
    """The figure series of scenario ``label``'s finished runs, per controller (in the experiment's order)."""
    ok = dataset.ok()
    here = ok[ok["scenario_label"] == label]
    groups = [(c.label, [dataset.series[i] for i in here.index[here["label"] == c.label]]) for c in exp.controllers]
    return [(name, g) for name, g in groups if g]


def full_gap(exp: TrajectoryExperiment, root: Path = canonical.DEFAULT_ROOT) -> tuple[str, Dataset] | None:
    """``(name, dataset)`` of the built-in experiment whose closed loops are ``exp``'s with the reference at
    every step (``reference_every = 1``, all else equal), from its canonical data in ``root``; None when
    ``exp`` has a reference at every step already, or no such data are committed."""
    s = exp.settings
    if s.reference is None or s.reference_every == 1:
        return None
    wanted = dataclasses.replace(s, reference_every=1)
    for name in experiments.builtin_names():
        other = experiments.load(name)
        if (other.settings == wanted and other.scenarios == exp.scenarios and other.controllers == exp.controllers
                and (Path(root) / name / "meta.json").exists()):
            return name, canonical.read(Path(root) / name).select(exp)
    return None


#: The gap statistics compared between every step and every k-th step: (metric, title, digits).
GAP_METRICS = (("gap_median", "gap median", 4), ("gap_p95", "gap p95", 4), ("gap_share_1e-6", "gap ≤ 1e-6", 3))


def sampling_section(exp: TrajectoryExperiment, dataset: Dataset, full: tuple[str, Dataset]) -> str:
    """How the gap statistics move between IPOPT on every step (``full``'s runs) and on every k-th
    (``dataset``'s), on the same closed loops: per scenario and controller, the medians over seeds at
    both samplings and the largest difference of one seed's value."""
    name, other = full
    k = exp.settings.reference_every
    here, there = (_metrics(d).set_index(["scenario_label", "label", "seed"]) for d in (dataset, other))
    common = here.index.intersection(there.index, sort=False)
    a, b = there.loc[common], here.loc[common]
    out = io.StringIO()
    out.write(f"\n## The gap on every {k}th step against every step\n\n"
              f"IPOPT solves the states of every {k}th step here (`reference_every = {k}`), of every step in "
              f"`{name}` (its canonical data: `results/{name}`). The closed loops are the same; per scenario and "
              f"controller, the median over seeds of each run's statistic on every step → on every {k}th, and "
              f"the largest change of one seed's ({len(common)} runs in both).\n\n")
    out.write("| scenario | controller | " + " | ".join(f"{title}: all → 1/{k} (max Δ)" for _, title, _ in GAP_METRICS)
              + " |\n|---|---|" + "---:|" * len(GAP_METRICS) + "\n")
    for scenario, label in ((s.label, c.label) for s in exp.scenarios for c in exp.controllers):
        rows = a.loc[[i for i in common if i[:2] == (scenario, label)]]
        if rows.empty:
            continue
        cells = []
        for metric, _, digits in GAP_METRICS:
            x, y = rows[metric], b.loc[rows.index, metric]
            cells.append(f"{_fmt(float(x.median()), digits)} → {_fmt(float(y.median()), digits)} "
                         f"({_fmt(float((y - x).abs().max()), digits)})")
        out.write(f"| {scenario} | {label} | " + " | ".join(cells) + " |\n")
    largest = {metric: _fmt(float((b[metric] - a[metric]).abs().max()), digits) for metric, _, digits in GAP_METRICS}
    out.write(f"\nOver all {len(common)} runs, the largest change of one seed's gap median is {largest['gap_median']}, "
              f"of its p95 {largest['gap_p95']}, of its share within {TIGHT_GAP:g} {largest['gap_share_1e-6']}.\n")
    return out.getvalue()


def _metrics(dataset: Dataset) -> pd.DataFrame:
    """One row per finished run: its labels, seed and metrics."""
    ok = dataset.ok()
    return pd.concat([ok[["scenario_label", "label", "seed"]], pd.DataFrame(list(ok["summary"]), index=ok.index)],
                     axis=1)


def markdown(exp: TrajectoryExperiment, dataset: Dataset, full: tuple[str, Dataset] | None = None) -> str:
    """The report of ``exp`` from ``dataset``: per scenario its figure (:func:`write` draws them) and the
    table of metrics; with ``full`` (:func:`full_gap`), how its gap statistics move against IPOPT on
    every step."""
    runs = dataset.runs
    text = io.StringIO()
    s = exp.settings
    text.write(f"# {exp.name}\n\n{exp.description}\n\n")
    sampling = "" if s.reference is None or s.reference_every == 1 else \
        f" on the states of every {s.reference_every}th step (steps 0, {s.reference_every}, {2 * s.reference_every}, ...)"
    text.write(f"Closed loop {s.duration:g} s, Np = {s.horizon}, error model {s.model}; metaheuristics "
               f"{s.iterations} iterations x population {s.pop_size} per step; reference {s.reference}{sampling}.\n")
    text.write(f"\nWarm start ({s.warm_start}): {WARM_START_TEXT[s.warm_start]}\n")
    if exp.missing:
        text.write(f"\nMissing (named by the experiment but not registered): "
                   f"{', '.join(c.label for c in exp.missing)}.\n")
    if runs.empty:
        text.write("\nNo stored runs yet: run `beetlebench run` with the same options first.\n")
        return text.getvalue()
    table = summary_table(with_holding(exp, dataset))
    text.write("\nMedians over seeds, [min, max] where seeds differ. form: |δ| within 2° of 0 or 180°; "
               "δ→opt: within 2° of the posture's optimum; held: from then to the end, the share of the time it "
               "stays within 2° of it; branch at end: how many seeds end formed at δ = 0° or 180° (Eq. 53's error is "
               "zero on both, so a run can leave the posture's branch for the other); gap: J − J_IPOPT per step on the same state "
               "(cost units: metres of summed error, plus penalty). Solve times: [timings.md](timings.md).\n")
    text.write("\n## The issue's numbers\n\n" + checks(table))
    for sc in exp.scenarios:
        scenario = sc.build()
        text.write(f"\n## {scenario.title}\n\nPaper: {scenario.paper}.\n\n")
        if _groups(exp, dataset, sc.label):
            text.write(f"![{sc.label}]({sc.label}.png) ([svg]({sc.label}.svg))\n\n")
        text.write(markdown_table(table, sc.label))
    if full is not None:
        text.write(sampling_section(exp, dataset, full))
    text.write(NOTES)
    return text.getvalue()


def timings(exp: TrajectoryExperiment, dataset: Dataset) -> str:
    """What the run of the data measured: solve times per step, which change from run to run."""
    table = summary_table(dataset.runs)
    m = dataset.meta["machine"]
    text = io.StringIO()
    text.write(f"# {exp.name}: timings\n\nSolve times per step (medians over seeds, [min, max] where seeds differ): "
               "they change from machine to machine and run to run, so they are kept out of index.md. Time per "
               "step of a metaheuristic: its lockstep batch's wall time divided by its seeds; time/IPOPT: its "
               "median over IPOPT's on the same states.\n\n")
    text.write(f"Machine: {m['platform']}; {m['cpu']}; {m['cpus']} CPUs.\n")
    for sc in exp.scenarios:
        if len(table) and (table["scenario_label"] == sc.label).any():
            text.write(f"\n## {sc.label}\n\n" + markdown_table(table, sc.label, TIMING_COLUMNS))
    return text.getvalue()


def write(exp: TrajectoryExperiment, dataset: Dataset, out_dir, full: tuple[str, Dataset] | None = None
          ) -> list[Path]:
    """``index.md`` (:func:`markdown`, with ``full`` as there), ``timings.md`` (:func:`timings`) and each
    scenario's figure (PNG and SVG) in ``out_dir``."""
    out_dir = Path(out_dir)
    paths = [out_dir / "index.md", out_dir / "timings.md"]
    out_dir.mkdir(parents=True, exist_ok=True)
    paths[0].write_text(markdown(exp, dataset, full))
    paths[1].write_text(timings(exp, dataset))
    for sc in exp.scenarios:
        groups = _groups(exp, dataset, sc.label)
        if groups:
            paths += scenario_figure(sc.build(), groups, out_dir, sc.label)
    return paths


def board(dataset: Dataset) -> leaderboard.Board:
    """A trajectory experiment on the leaderboard: each controller's median over seeds of its mean
    receding-horizon objective per scenario (the cost every controller minimises); each scenario is
    its own group."""
    ok = dataset.ok()
    cost = pd.DataFrame({"scenario": ok["scenario_label"], "controller": ok["label"],
                         "objective": [s["objective_mean"] for s in ok["summary"]]})
    table = cost.groupby(["scenario", "controller"], sort=False)["objective"].median().unstack("controller")
    table = table.reindex(columns=list(dict.fromkeys(ok["label"])))
    e = dataset.meta["experiment"]
    return leaderboard.make(e["name"], e.get("description", ""), "trajectory",
                            "median over seeds of the mean receding-horizon objective per scenario", table,
                            {scenario: [scenario] for scenario in table.index})


#: The leaderboard's readers of both kinds of canonical data (``beetlebench leaderboard``).
READERS = {**leaderboard.READERS, canonical.FORMAT: lambda folder: board(canonical.read(folder))}

