"""The store's algorithms as guests on the committed boards: ``beetlebench leaderboard --with STORE``.

A user who ran an algorithm of their own on a committed experiment's setup (``beetlebench assess``, or
``beetlebench run`` of a file with that setup) wants to see it on every board of ``reports/index.md``
without writing into ``results/`` or ``reports/``. For each committed benchmark experiment, a *guest* is
an algorithm of the store — an (implementation, code version, parameters) triple of its runs — whose
runs cover the experiment's whole setup (every problem at every committed seed, under the run keys the
experiment gives them on the store's numerics profile). Its runs are joined with the committed ones by
:func:`harness.report.assess.join` and ranked by the board of the experiment
(:func:`harness.report.leaderboard.benchmark_board`). An algorithm of the store that is one of the
committed algorithms (the same triple) is not a guest; one that covers only part of the setup is named
on the page, not ranked.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

import optimizers
from harness.report import assess, canonical, leaderboard
from harness.run import experiment as experiments


@dataclasses.dataclass(frozen=True)
class Guest:
    label: str  # its registered name, its parameters where they differ from the name's preset
    name: str  # the registered name whose class has the implementation
    params: dict  # those that differ from the preset
    runs: int  # the setup's runs it has, stored ok


def _registered(implementation: str) -> str | None:
    """The first registered name whose class is ``implementation`` (None: not registered here)."""
    for name in optimizers.available():
        if getattr(optimizers.entry(name).cls, "implementation", None) == implementation:
            return name
    return None


def guests(dataset: canonical.Dataset, folder: Path, store) -> tuple[list[Guest], list[str]]:
    """The store's algorithms with runs of ``dataset``'s setup: the complete ones, and a line for each
    algorithm that covers only part of it or is not registered here."""
    exp = assess.committed_experiment(dataset, folder)
    committed = {(a["implementation"], a["version"], json.dumps(a["params"], sort_keys=True))
                 for a in dataset.meta["algorithms"]}
    problems = {(built.name, built.dim) for built in (p.build() for p in exp.problems)}
    found, partial = [], []
    rows = store.runs()
    if rows.empty:
        return [], []
    inside = np.array([(p, d) in problems for p, d in zip(rows["problem"], rows["dim"])], dtype=bool)
    rows = rows[inside & (rows["pop_size"] == exp.pop_size).to_numpy()]
    for (implementation, version, params), _ in rows.groupby(["implementation", "version", "params"], sort=True):
        params_sorted = json.dumps(json.loads(params), sort_keys=True)
        if (implementation, version, params_sorted) in committed:
            continue
        name = _registered(implementation)
        if name is None:
            partial.append(f"{implementation} (code version {version}): not registered here, so its runs cannot be read")
            continue
        own = _own(name, json.loads(params))
        label = name + (f" [{', '.join(f'{k}={v}' for k, v in sorted(own.items()))}]" if own else "")
        spec = experiments.AlgorithmSpec(label=label, name=name, params=own)
        try:
            spec.build()
        except (TypeError, ValueError, LookupError) as exc:
            partial.append(f"{implementation}: its stored parameters no longer build it ({exc})")
            continue
        mine = dataclasses.replace(exp, algorithms=(spec,), missing=())
        keys = [experiments.run_key(experiments.run_spec(spec, p, mine, s)) for p in mine.problems_for(spec) for s in exp.seeds]
        done = len(store.done(keys))
        if done == 0:
            continue
        if done < len(keys):
            partial.append(f"{label}: {done:,} of the {len(keys):,} runs of the setup (not ranked)")
            continue
        taken = {a["label"] for a in dataset.meta["algorithms"]}
        found.append(Guest(label if label not in taken else f"{label} (store)", name, own, done))
    return found, partial


def _own(name: str, params: dict) -> dict:
    """The stored parameters that differ from the registered name's preset (what the entry's spec gives)."""
    built = optimizers.get(name).params()
    return {k: v for k, v in params.items() if built.get(k) != v}


def boards(results: Path, store, store_path: Path, readers=None) -> tuple[list[leaderboard.Board], list[str]]:
    """Every board of :func:`leaderboard.build` with the store's guests placed on the benchmark boards, and
    the lines saying who joined which board (and who could not)."""
    out, notes = [], []
    for board, folder in zip(leaderboard.build(results, readers), leaderboard.folders(results)):  # in one order
        if board.kind != "benchmark" or canonical.format_of(folder) != canonical.FORMAT:
            out.append(board)
            continue
        dataset = canonical.read(folder)
        found, partial = guests(dataset, folder, store)
        for g in found:
            spec = experiments.AlgorithmSpec(label=g.label, name=g.name, params=g.params)
            exp = dataclasses.replace(assess.committed_experiment(dataset, folder), algorithms=(spec,), missing=())
            where = f"store {store_path}"
            dataset = assess.join(dataset, canonical.from_store(exp, store),
                                  {"committed": assess.provenance(dataset, folder), "store": where})
        if found:
            board = leaderboard.benchmark_board(dataset)
            notes.append(f"{board.name}: from the store, {', '.join(g.label for g in found)}")
        notes += [f"{board.name}: {line}" for line in partial]
        out.append(board)
    return out, notes
