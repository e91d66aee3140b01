"""Runs of BBOB problems exported in COCO's data format, for cocopp.

The layout is what COCO's ``bbob`` logger writes (code-experiments/src/logger_bbob.c in numbbo/coco, data
format ``bbob-new2``; as cocoex 2.8.2 writes it), read by ``cocopp.pproc.DataSetList`` and ``cocopp.main``
(``cocopp/pproc.py``, ``readalign.py``). One folder per algorithm::

    ALG/bbobexp_f<F>.info                   the index: three lines per dimension
    ALG/data_f<F>/bbobexp_f<F>_DIM<D>.dat   target-triggered rows, one block per run
    ALG/data_f<F>/bbobexp_f<F>_DIM<D>.tdat  budget-triggered rows, one block per run

An index entry is the line ``suite = 'bbob', funcId = F, DIM = D, Precision = 1.000e-08, algId = 'ALG',
coco_version = '2.8.2', logger = 'bbob', data_format = 'bbob-new2'``, a comment line (``%`` and the
algorithm, experiment and seeds), and the data file followed by ``instance:evaluations|Δf`` per run (Δf
as ``%.1e``, as the logger writes it). cocoex 2.8.2 appends ``settings = ''`` to the first line; it is left
out here because cocopp warns about it as an unknown attribute and iohinspector 0.0.8 then cannot parse the
index at all.

A data block is the logger's header, ``% f evaluations | g evaluations | best noise-free fitness - Fopt
(f_opt) + sum g_i+ | measured fitness | best measured fitness or single-digit g-values | x1 | x2...``,
then rows ``evaluations 0 Δf f f``: no constraints are evaluated, and the harness records the
best-so-far once per iteration, not each evaluation's value, so the measured fitness is the best-so-far
(as in the logger's own last ``.tdat`` row), and no x is written (the logger omits it from 22 variables
on; cocopp reads none). What a run recorded: its best-so-far at the end of each iteration, and the
evaluation at which it first reached each target f* + Δ of :data:`harness.run.targets.RECORDED` (the
store's ``first_hits``; from canonical data, its ladder's runtimes):

- ``.dat``: a row at each first hit, ``(evaluation, Δ)``: the evaluation is COCO's, so cocopp's
  ``detEvals`` at those targets is our runtime and its aRT ours (``tests/test_coco.py``); the Δf there
  is the target's Δ, an upper bound of the best Δf at that evaluation (the run records the
  evaluation, not the value). Among them the iterations at which the best Δf first reached a new
  target 10^(k/20) (the logger's default of 20 target triggers a decade, down to the precision 1e-8;
  Δf = 0 is one more), and the run's last evaluation, as cocoex writes it; where the logger would write
  a row inside an iteration at a level the run did not record, the row is at that iteration's end;
- ``.tdat``: the iterations during which the run passed one of the logger's evaluation triggers,
  ⌊10^(i/20)⌋ and D·{1, 2, 5}·10^k, and the last evaluation.

Both open with a row at evaluation 1, which the logger always writes and cocopp takes as a run's start:
nothing is recorded before the initial population is evaluated, so that row holds 3e21, the value the
logger writes for an infinite f.

Only BBOB problems are exported (``bbob_fFFF``, whose instance is each run's seed, and
``bbob_fFFF_iII_dDD``, a fixed instance): Δf = f − f_opt is the family's stored value and a fixed
instance's value minus its optimum (:class:`harness.report.iohprofiler.Exported`); Fopt, and f = Δf +
Fopt, are the instance's, from :func:`problems.bbob.instance_data` (its ``optimum``, COCO's
``best_value``, which the logger prints as Fopt).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from harness.report import iohprofiler
from harness.report.tables import seed_range
from harness.run.targets import RECORDED
from problems.bbob import instance_data, parse

COCO_VERSION = "2.8.2"  # the cocoex whose output this mirrors
DATA_FORMAT = "bbob-new2"
PRECISION = 1e-8
TARGET_TRIGGERS = 20  # a decade, the logger's default number_target_triggers
EVALUATION_TRIGGERS = 20  # a decade, the logger's default number_evaluation_triggers
BASE_EVALUATIONS = (1, 2, 5)  # times D times 10^k, the logger's default base_evaluation_triggers
OPENING = 3e21  # the logger's value for an infinite f
HEADER = ("% f evaluations | g evaluations | best noise-free fitness - Fopt ({fopt:13.12e}) + sum g_i+ | "
          "measured fitness | best measured fitness or single-digit g-values | x1 | x2...")


def check(meta: dict) -> None:
    """A ValueError naming the experiment's problems that are not BBOB problems."""
    other = [p["label"] for p in meta["problems"] if parse(p["name"]) is None]
    if other:
        raise ValueError(f"COCO's format holds BBOB problems only (bbob_fFFF, bbob_fFFF_iII_dDD); "
                         f"{', '.join(other)} {'is' if len(other) == 1 else 'are'} not one "
                         "(the IOHprofiler export takes any problem)")


def levels(delta: np.ndarray) -> np.ndarray:
    """The target-trigger exponent of Δf values: ⌈20·log10 max(Δf, 1e-8)⌉, and one lower for Δf = 0
    (``coco_observer_targets_trigger`` in coco_observer.c)."""
    delta = np.asarray(delta, dtype=float)
    exponent = np.ceil(np.log10(np.maximum(delta, PRECISION)) * TARGET_TRIGGERS)
    return np.where(delta > 0, exponent, exponent - 1)


def target_rows(rows: list[tuple[int, float]], kept=frozenset()) -> list[tuple[int, float]]:
    """Of the improvement rows ``(evaluations, Δf)``, the first, those reaching a new target, the last,
    and those at the evaluations ``kept`` (the first hits)."""
    level = levels([v for _, v in rows])
    new = np.concatenate([[True], level[1:] < np.minimum.accumulate(level)[:-1]])
    new[-1] = True
    return [row for row, keep in zip(rows, new) if keep or row[0] in kept]


def with_first_hits(rows: list[tuple[int, float]], hits) -> list[tuple[int, float]]:
    """The improvement rows ``(evaluations, Δf)`` (the last at the run's end) with a row ``(evaluation,
    Δ)`` at each first hit of ``hits`` (an (M,) array of evaluations against :data:`RECORDED`'s Δ, 0 or
    -1 for none), as one best-so-far: per evaluation its least Δf, and only rows below every earlier one,
    the run's end kept."""
    least: dict[int, float] = {}
    for e, v in rows + [(int(h), float(d)) for h, d in zip(hits, RECORDED) if h > 0]:
        least[e] = min(v, least.get(e, np.inf))
    out, low = [], np.inf
    for e in sorted(least):
        if least[e] < low:
            out.append((e, least[e]))
            low = least[e]
    end = rows[-1][0]
    return out if out[-1][0] == end else out + [(end, low)]


def evaluation_triggers(dim: int, up_to: int) -> np.ndarray:
    """The evaluation counts up to ``up_to`` at which the logger writes a ``.tdat`` row."""
    first = np.floor(10 ** (np.arange(EVALUATION_TRIGGERS * np.log10(max(up_to, 1)) + 1) / EVALUATION_TRIGGERS))
    decades = 10 ** np.arange(int(np.log10(max(up_to, 1))) + 1)
    second = dim * np.outer(decades, BASE_EVALUATIONS).ravel()
    return np.unique(np.concatenate([first, second]))


def budget_rows(evals: np.ndarray, delta: np.ndarray, evals_used: int, dim: int) -> list[tuple[int, float]]:
    """Of the per-iteration records, those during which an evaluation trigger was passed, and the last."""
    passed = np.searchsorted(evaluation_triggers(dim, evals_used), evals, side="right")
    keep = passed > np.concatenate([[0], passed[:-1]])
    rows = [(int(e), float(v)) for e, v in zip(evals[keep], delta[keep])]
    if rows[-1][0] != evals_used:
        rows.append((int(evals_used), float(delta[-1])))
    return rows


def block(rows: list[tuple[int, float]], fopt: float) -> str:
    """One run's data block: the header and ``evaluations 0 Δf f f`` rows, opened at evaluation 1."""
    lines = [HEADER.format(fopt=fopt)]
    for e, delta in iohprofiler.opened(rows, OPENING):
        f = delta + fopt
        lines.append(f"{e} 0 {delta:+.16e} {f:+.16e} {f:+.16e}")
    return "\n".join(lines)


def fopt(problem: iohprofiler.Exported, seed: int) -> float:
    """The optimum the logger prints as Fopt for the BBOB instance a run of ``problem`` with ``seed``
    evaluated: COCO's ``best_value``, f_opt for every function but f20 (about 2e-15 above it there)."""
    return float(instance_data(problem.fid, problem.instance_of(seed), problem.dim).optimum)


def write(runs: pd.DataFrame, meta: dict, folder: Path) -> list[Path]:
    """Export ``runs`` (as :func:`harness.report.iohprofiler.write` takes them) of the experiment described
    by ``meta`` into ``folder``; a ValueError if it has problems other than BBOB's. Returns the ``.info``
    files written."""
    check(meta)
    algorithms = {a["label"]: a for a in meta["algorithms"]}
    experiment = meta["experiment"]
    written = []
    for alg, function, by_dim in iohprofiler.groups(runs, meta):
        base = folder / iohprofiler.file_name(alg)
        info = algorithms[alg]
        entries = []
        for dim, members in by_dim:
            data = Path(f"data_f{function.fid}") / f"bbobexp_f{function.fid}_DIM{dim}"
            (base / data).parent.mkdir(parents=True, exist_ok=True)
            dat, tdat, record = [], [], []
            for problem, run in members:
                evals, delta = np.asarray(run.trace_evals), problem.values(run.trace)
                at_opt = fopt(problem, run.seed)
                used = int(run.evals_used)
                rows = iohprofiler.improvements(evals, delta, used)
                hits = getattr(run, "first_hits", None)
                if hits is None:
                    dat.append(block(target_rows(rows), at_opt))
                else:
                    dat.append(block(target_rows(with_first_hits(rows, hits), {int(h) for h in hits if h > 0}),
                                     at_opt))
                tdat.append(block(budget_rows(evals, delta, used, dim), at_opt))
                record.append(f"{problem.instance_of(run.seed)}:{used}|{float(problem.values(run.best_f)):.1e}")
            (base / data).with_suffix(".dat").write_text("\n".join(dat) + "\n")
            (base / data).with_suffix(".tdat").write_text("\n".join(tdat) + "\n")
            seeds = sorted({int(run.seed) for _, run in members})
            entries.append(
                f"suite = 'bbob', funcId = {function.fid}, DIM = {dim}, Precision = {PRECISION:.3e}, "
                f"algId = '{alg}', coco_version = '{COCO_VERSION}', logger = 'bbob', data_format = '{DATA_FORMAT}'\n"
                f"% {info['implementation']} version {info['version']}; experiment {experiment['name']}, "
                f"seeds {seed_range(seeds)}; best-so-far recorded once per iteration, first hits of the targets\n"
                f"{data.as_posix()}.dat, " + ", ".join(record))
        path = base / f"bbobexp_f{function.fid}.info"
        path.write_text("\n".join(entries) + "\n")
        written.append(path)
    return written
