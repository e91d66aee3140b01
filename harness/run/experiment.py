"""Experiments as data: a TOML file names algorithms, problems, seeds and a budget.

```toml
name = "paper-table2"
description = "..."
seeds = { start = 0, count = 100 }     # or a list: [0, 1, 2]
pop_size = 30
reference = "paper_table2.csv"         # published values shown beside ours (optional; or a list of tables)

[budget]
iterations = 500                       # and/or max_evals = 15000, or evals_per_dim = 1000 (COCO's budgets)
# stop_at_target = true                # stop a run at f* + 1e-8, the final target (default: spend the budget)

[[algorithms]]
name = "DBO"                           # a registered optimizer
label = "DBO"                          # its column in reports (default: name)
params = { dance_exclusion = false }   # overrides of the defaults (optional)

[[problems]]
name = "f1"
dim = 30                               # optional for f1-f7 (default 30)
# lower = -5.0, upper = 5.0            # optional: another box (scalars or D values)
```
``problems`` may also be a plain list: ``problems = ["f1", "f2", {name = "f5", dim = 10}]``, and an
entry may name a whole suite at some dimensions: ``{suite = "bbob", dims = [5, 20]}`` is every member
of the suite (``problems.suite("bbob")``: bbob_f001 ... bbob_f024) at dim 5, then every one at 20.
``targets = "coco"`` (top level) takes COCO's 51 targets f* + 10^k, k = 2, 1.8, ..., -8, for the
fixed-target views instead of the default half-decade ladder (:data:`harness.report.fixed_target.LADDERS`).

An algorithm that is not registered is kept as *missing*: it is reported, never
silently dropped, and the rest of the experiment still runs. An algorithm whose optimizer does not
support a problem (:meth:`optimizers.base.Optimizer.unsupported_reason`: SHGO's simplicial sampling
above D = 10) does not run it: the pair is left out of the plan, the keys and the data
(:meth:`Experiment.problems_for`), and the summary and report say so, one line per algorithm
(:func:`not_run_line`), as for an algorithm restricted to some seeds.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import tomllib
from importlib import resources
from pathlib import Path

import optimizers
import problems
from harness.run import numerics
from harness.run.loop import check_seeds, schedule
from harness.run.targets import LADDERS


#: The names of the fixed-target ladders an experiment may choose (:data:`harness.run.targets.LADDERS`).
TARGET_LADDERS = tuple(LADDERS)
#: The last target of every ladder, Δ = 10^-8 above f*: where a run stops if the experiment asks.
FINAL_TARGET = 1e-8
#: How a run that stops at the target is charged, in its key: through the first point that reaches it
#: (:class:`harness.run.context.Context` ``stop_at``; before, the whole request that reached it was).
STOP_RULE = "at the first point"


class ExperimentError(ValueError):
    """An experiment file or name is malformed or refers to something unknown."""


@dataclasses.dataclass(frozen=True)
class AlgorithmSpec:
    label: str
    name: str
    params: dict
    seeds: tuple[int, ...] | None = None  # runs only these of the experiment's seeds (None: all of them)
    paper: str | None = None  # the published algorithm it is a reading of, compared with (None: its label)

    def build(self):
        return optimizers.get(self.name, **self.params)


@dataclasses.dataclass(frozen=True)
class ProblemSpec:
    name: str
    dim: int | None = None
    lower: float | list | None = None  # another box than the registered one
    upper: float | list | None = None

    def build(self):
        problem = problems.get(self.name, dim=self.dim)
        if self.lower is None and self.upper is None:
            return problem
        lower = problem.lower if self.lower is None else self.lower
        upper = problem.upper if self.upper is None else self.upper
        return problem.with_bounds(lower, upper)

    @property
    def label(self) -> str:
        label = self.name if self.dim is None else f"{self.name}@{self.dim}"
        if self.lower is not None or self.upper is not None:
            label += f"[{self.lower},{self.upper}]"
        return label


@dataclasses.dataclass(frozen=True)
class Experiment:
    name: str
    description: str
    algorithms: tuple[AlgorithmSpec, ...]
    missing: tuple[AlgorithmSpec, ...]  # named but not registered
    problems: tuple[ProblemSpec, ...]
    seeds: tuple[int, ...]
    pop_size: int
    iterations: int | None
    max_evals: int | None
    reference: str | list[str] | None  # the published table(s) beside ours (harness/report/data)
    source: str  # the TOML text, for reproducibility blocks
    evals_per_dim: int | None = None  # a budget of evals_per_dim * D evaluations per run (COCO's practice)
    targets: str = "half-decades"  # the fixed-target ladder: a key of harness.report.fixed_target.LADDERS
    stop_at_target: bool = False  # stop a run once it reaches f* + FINAL_TARGET

    def with_seeds(self, seeds) -> "Experiment":
        """The experiment on other seeds (``--seeds``, a shard); an algorithm restricted to some seeds
        keeps only those of them that are among the new ones. A seed a problem has no run for (seed 0 of
        a BBOB family) is an error naming it and the problem."""
        exp = dataclasses.replace(self, seeds=check_seeds(seeds))
        _check_problem_seeds(exp, [p.build() for p in exp.problems], exp.name)
        return exp

    def seeds_for(self, algorithm: AlgorithmSpec) -> tuple[int, ...]:
        """The seeds ``algorithm`` runs: the experiment's, or those of them its entry restricts it to."""
        if algorithm.seeds is None:
            return self.seeds
        own = set(algorithm.seeds)
        return tuple(s for s in self.seeds if s in own)

    def problems_for(self, algorithm: AlgorithmSpec) -> tuple[ProblemSpec, ...]:
        """The problems ``algorithm`` runs: the experiment's, without those its optimizer does not support."""
        return tuple(p for p in self.problems if (algorithm.label, p.label) not in self._unsupported)

    def not_run(self, algorithm: AlgorithmSpec) -> dict[str, str]:
        """``{problem label: why}`` of the problems ``algorithm`` does not run (its optimizer's
        :meth:`~optimizers.base.Optimizer.unsupported_reason`), in the experiment's order; empty for most."""
        return {p.label: self._unsupported[algorithm.label, p.label] for p in self.problems
                if (algorithm.label, p.label) in self._unsupported}

    def not_run_lines(self) -> tuple[str, ...]:
        """One line per algorithm that does not run some of the problems, saying which and why (:func:`not_run_line`)."""
        dims = {label: problem.dim for label, problem in self._built}
        return tuple(not_run_line(a.label, self.not_run(a), dims) for a in self.algorithms if self.not_run(a))

    @functools.cached_property
    def _built(self) -> list[tuple[str, object]]:
        """``(label, problem)`` of every problem, built once (on first use, kept with the experiment)."""
        return [(p.label, p.build()) for p in self.problems]

    @functools.cached_property
    def _unsupported(self) -> dict[tuple[str, str], str]:
        """``{(algorithm label, problem label): reason}`` of every pair an optimizer does not support
        (each optimizer built once; computed on first use, kept with the experiment)."""
        out = {}
        for alg in self.algorithms:
            opt = alg.build()
            for label, problem in self._built:
                reason = opt.unsupported_reason(problem)
                if reason is not None:
                    out[alg.label, label] = reason
        return out

    def stop_at(self, problem) -> float | None:
        """Where a run on ``problem`` stops, when the experiment asks runs to stop at the final target."""
        return problem.optimum + FINAL_TARGET if self.stop_at_target else None

    def max_evals_for(self, dim: int) -> int | None:
        """The evaluation budget of a run at dimension ``dim``: ``evals_per_dim * dim`` when the budget is
        given per dimension, else ``max_evals``."""
        return self.max_evals if self.evals_per_dim is None else self.evals_per_dim * dim


def not_run_line(label: str, not_run: dict[str, str], dims: dict[str, int]) -> str:
    """One line saying which problems algorithm ``label`` does not run and why: ``"SHGO does not run the
    problems at D = 20 (all 24): its simplicial sampling ..."``. ``not_run``: problem label -> reason, as
    :meth:`Experiment.not_run`; ``dims``: every problem's label -> its dimension, to say "the problems at
    D = 20" where it runs none there (naming them when they are at most 8). Problems of one reason go
    together."""
    by_reason: dict[str, list[str]] = {}
    for problem, reason in not_run.items():
        by_reason.setdefault(reason, []).append(problem)
    parts = []
    for reason, labels in by_reason.items():
        whole, listed = [], []
        for dim in dict.fromkeys(dims[p] for p in labels):
            at = [p for p in labels if dims[p] == dim]
            if len(at) > 1 and len(at) == sum(d == dim for d in dims.values()):
                whole.append(f"the problems at D = {dim} ({', '.join(at) if len(at) <= 8 else f'all {len(at)}'})")
            else:
                listed.extend(at)
        parts.append(f"{', '.join(listed + whole)}: {reason}")
    return f"{label} does not run {'; '.join(parts)}"


def builtin_names(kind: str = "benchmark") -> list[str]:
    """Names of the experiments of ``kind`` shipped with the package (``"trajectory"`` for the closed loops)."""
    folder = resources.files("harness.run") / "experiments"
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir()
                  if p.name.endswith(".toml") and tomllib.loads(p.read_text()).get("kind", "benchmark") == kind)


def source(name_or_path: str, kind: str = "benchmark") -> tuple[str, str]:
    """``(TOML text, origin)`` of a built-in experiment of ``kind`` by name, or of a TOML file by path."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise ExperimentError(f"experiment file {name_or_path!r} does not exist")
        return path.read_text(), str(path)
    if name_or_path in builtin_names(kind):
        return (resources.files("harness.run") / "experiments" / f"{name_or_path}.toml").read_text(), name_or_path
    other = "trajectory" if kind == "benchmark" else "benchmark"
    if name_or_path in builtin_names(other):
        raise ExperimentError(f"{name_or_path!r} is a {other} experiment, not a {kind} one "
                              f"(`beetlebench run {name_or_path}` runs either kind)")
    what = "experiment" if kind == "benchmark" else f"{kind} experiment"
    raise ExperimentError(f"unknown {what} {name_or_path!r}; built-in: {', '.join(builtin_names(kind))} "
                          "(or give a path to a .toml file)")


KINDS = ("benchmark", "trajectory")


def kind(name_or_path: str) -> str:
    """``"benchmark"`` or ``"trajectory"``: the kind of a built-in experiment or of a TOML file."""
    for k in KINDS:
        if name_or_path in builtin_names(k):
            return k
    path = Path(name_or_path)
    if not (path.suffix == ".toml" or path.exists()):
        builtin = ", ".join(n for k in KINDS for n in builtin_names(k))
        raise ExperimentError(f"unknown experiment {name_or_path!r}; built-in: {builtin} (or give a path to a "
                              ".toml file)")
    text, origin = source(name_or_path)
    try:
        value = tomllib.loads(text).get("kind", "benchmark")
    except tomllib.TOMLDecodeError as exc:
        raise ExperimentError(f"{origin}: malformed TOML: {exc}") from None
    if value not in KINDS:
        raise ExperimentError(f"{origin}: unknown kind {value!r}; experiments are kind = \"benchmark\" (the "
                              "default) or \"trajectory\"")
    return value


def load(name_or_path: str) -> Experiment:
    """A built-in experiment by name, or a TOML file by path."""
    return parse(*source(name_or_path))


def parse(text: str, origin: str = "<string>") -> Experiment:
    """An :class:`Experiment` from TOML text; every error names ``origin``."""
    return build_from_toml(_build, text, origin)


def build_from_toml(build, text: str, origin: str):
    """``build(data, text, origin)`` on the parsed TOML; any error becomes one ExperimentError naming ``origin``."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ExperimentError(f"{origin}: malformed TOML: {exc}") from None
    try:
        return build(data, text, origin)
    except ExperimentError:
        raise
    except (ValueError, TypeError, LookupError) as exc:
        raise ExperimentError(f"{origin}: {str(exc).splitlines()[0]}") from None


def _build(data: dict, text: str, origin: str) -> Experiment:
    value = data.get("kind", "benchmark")
    if value == "trajectory":
        raise ExperimentError(f"{origin} is a trajectory experiment: load it with harness.trajectory.experiment.load "
                              f"(`beetlebench run {origin}` runs either kind)")
    if value != "benchmark":
        raise ExperimentError(f"{origin}: unknown kind {value!r}; experiments are kind = \"benchmark\" (the default) "
                              "or \"trajectory\"")
    known = {"kind", "name", "description", "seeds", "pop_size", "budget", "algorithms", "problems", "reference",
             "targets"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ExperimentError(f"{origin}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(known))}")
    for key in ("algorithms", "problems", "budget"):
        if key not in data:
            raise ExperimentError(f"{origin}: missing [{key}]")
    budget = data["budget"]
    if not isinstance(budget, dict) or not budget or not set(budget) <= {"iterations", "max_evals", "evals_per_dim", "stop_at_target"}:
        raise ExperimentError(f"{origin}: [budget] takes iterations and/or max_evals or evals_per_dim, and "
                              f"stop_at_target, got {budget!r}")
    if not isinstance(budget.get("stop_at_target", False), bool):
        raise ExperimentError(f"{origin}: [budget] stop_at_target is true or false, got {budget['stop_at_target']!r}")
    if "max_evals" in budget and "evals_per_dim" in budget:
        raise ExperimentError(f"{origin}: [budget] takes max_evals or evals_per_dim (evaluations per run, or per "
                              "run and dimension), not both")
    targets = data.get("targets", TARGET_LADDERS[0])
    if targets not in TARGET_LADDERS:
        raise ExperimentError(f"{origin}: targets = {targets!r} is not a target ladder; choose one of "
                              f"{', '.join(map(repr, TARGET_LADDERS))}")
    algorithms, missing = [], []
    registered = set(optimizers.available())
    for item in _as_list(data["algorithms"], "algorithms"):
        spec = _algorithm(item)
        if spec.name not in registered:
            if spec.name in optimizers.broken_plugins() or spec.name in optimizers.clashes():
                optimizers.get(spec.name)  # raises PluginError: why the plugin failed to load, or which clash
            missing.append(spec)
            continue
        spec.build()  # validates the parameters now, not in a worker
        algorithms.append(spec)
    problem_specs, built = [], []  # each problem built once: validates it now, not in a worker
    for item in _as_list(data["problems"], "problems"):
        for spec in _problems(item):
            built.append(spec.build())
            problem_specs.append(spec)
    labels = [p.label for p in problem_specs]
    if len(set(labels)) != len(labels):
        twice = sorted({x for x in labels if labels.count(x) > 1})
        raise ExperimentError(f"{origin}: problems listed twice: {', '.join(twice)}")
    exp = Experiment(
        name=str(data.get("name", Path(origin).stem)),
        description=str(data.get("description", "")),
        algorithms=tuple(algorithms),
        missing=tuple(missing),
        problems=tuple(problem_specs),
        seeds=check_seeds(seeds_from_toml(data.get("seeds", {"start": 0, "count": 1}))),
        pop_size=data.get("pop_size", 30),
        iterations=budget.get("iterations"),
        max_evals=budget.get("max_evals"),
        reference=data.get("reference"),
        source=text,
        evals_per_dim=budget.get("evals_per_dim"),
        targets=targets,
        stop_at_target=budget.get("stop_at_target", False),
    )
    _check_reference(exp.reference, origin)
    _check_problem_seeds(exp, built, origin)
    unknown_optimum = [s.label for s, p in zip(problem_specs, built) if exp.stop_at_target and p.optimum is None]
    if unknown_optimum:
        raise ExperimentError(f"{origin}: stop_at_target needs a known optimum; {', '.join(unknown_optimum)} has none")
    if exp.algorithms:  # validates the budget
        for dim in sorted({p.dim for p in built}):
            schedule(exp.algorithms[0].build(), exp.pop_size, exp.iterations, exp.max_evals_for(dim))
    labels = [a.label for a in exp.algorithms + exp.missing]
    if len(set(labels)) != len(labels):
        raise ExperimentError(f"{origin}: algorithm labels must be unique, got {labels}")
    for alg in exp.algorithms + exp.missing:
        outside = sorted(set(alg.seeds or ()) - set(exp.seeds))
        if outside:
            raise ExperimentError(f"{origin}: algorithm {alg.label!r} names seeds {outside[:5]} that are not among "
                                  "the experiment's seeds; an algorithm's seeds choose some of the experiment's")
    return exp


def _check_problem_seeds(exp: Experiment, built: list, origin: str) -> None:
    """Each problem (``built``, of ``exp.problems``) takes every seed an algorithm of ``exp`` runs it on, or
    the experiment is refused naming the seed and the problem (:meth:`problems.base.Problem.check_seeds`:
    a BBOB family has no instance 0), before anything runs."""
    seeds = sorted({s for alg in exp.algorithms for s in exp.seeds_for(alg)})
    for problem in built:
        try:
            problem.check_seeds(seeds)
        except ValueError as exc:
            raise ExperimentError(f"{origin}: {exc}") from None


def _check_reference(reference, origin) -> None:
    """``reference`` is a published table's file name or a list of them (which are shipped is the report's
    concern: :func:`harness.report.tables.reference_table`)."""
    if reference is None:
        return
    names = [reference] if isinstance(reference, str) else reference
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ExperimentError(f"{origin}: reference is a table's file name or a list of them, got {reference!r}")


def _as_list(value, key):
    if not isinstance(value, list) or not value:
        raise ExperimentError(f"[{key}] must be a non-empty list")
    return value


def _algorithm(item) -> AlgorithmSpec:
    if isinstance(item, str):
        item = {"name": item}
    if not isinstance(item, dict) or "name" not in item or not set(item) <= {"name", "label", "params", "seeds", "paper"}:
        raise ExperimentError(f"an algorithm entry takes name, label, params, seeds and paper, got {item!r}")
    seeds = check_seeds(seeds_from_toml(item["seeds"])) if "seeds" in item else None
    return AlgorithmSpec(label=str(item.get("label", item["name"])), name=str(item["name"]),
                         params=dict(item.get("params", {})), seeds=seeds,
                         paper=None if "paper" not in item else str(item["paper"]))


def _problems(item) -> list[ProblemSpec]:
    """The problems of one entry: a name, a table {name, dim, lower, upper}, or a suite {suite, dims}."""
    if isinstance(item, str):
        item = {"name": item}
    if isinstance(item, dict) and "suite" in item:
        if set(item) != {"suite", "dims"} or not isinstance(item["dims"], list) or not item["dims"]:
            raise ExperimentError(f"a suite entry takes suite and dims (a non-empty list), got {item!r}")
        members = problems.suite(str(item["suite"]))
        return [ProblemSpec(name=name, dim=dim) for dim in item["dims"] for name in members]
    if not isinstance(item, dict) or "name" not in item or not set(item) <= {"name", "dim", "lower", "upper"}:
        raise ExperimentError(f"a problem entry takes name, dim, lower and upper (or suite and dims), got {item!r}")
    return [ProblemSpec(name=str(item["name"]), dim=item.get("dim"), lower=item.get("lower"), upper=item.get("upper"))]


def seeds_from_toml(value):
    if isinstance(value, dict):
        if set(value) != {"start", "count"}:
            raise ExperimentError(f"seeds as a table takes start and count, got {value!r}")
        start, count = value["start"], value["count"]
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in (start, count)):
            raise ExperimentError(f"seeds start and count must be integers, got {value!r}")
        return range(start, start + count)
    if isinstance(value, list):
        return value
    raise ExperimentError(f"seeds must be a list of integers or {{start, count}}, got {value!r}")


def parse_seeds(text: str) -> tuple[int, ...]:
    """Seeds from the command line: ``0..99`` (inclusive), ``3,5,8`` or ``17``."""
    try:
        if ".." in text:
            lo, hi = text.split("..")
            return check_seeds(range(int(lo), int(hi) + 1))
        return check_seeds([int(s) for s in text.split(",")])
    except ValueError:
        raise ExperimentError(f"--seeds takes integers like 0..99, 3,5,8 or 17; got {text!r}") from None


def shard(seeds: tuple[int, ...], i: int, n: int) -> tuple[int, ...]:
    """The ``i``-th (1-based) of ``n`` disjoint, covering slices of ``seeds``: every n-th seed from the i-th."""
    if not 1 <= i <= n:
        raise ExperimentError(f"shard {i}/{n}: need 1 <= I <= N")
    part = tuple(seeds[i - 1 :: n])
    if not part:
        raise ExperimentError(f"shard {i}/{n}: this slice of the {len(seeds)} seeds is empty; use a smaller N")
    return part


# -- runs and their keys ---------------------------------------------------


def run_spec(algorithm: AlgorithmSpec, problem: ProblemSpec, exp: Experiment, seed: int) -> dict:
    """The identity of one run: everything that decides its numbers, and nothing else (the numerics
    profile of this process included: :func:`harness.run.numerics.fingerprint`)."""
    opt = algorithm.build()
    prob = problem.build()
    return {
        "implementation": type(opt).implementation,
        "version": type(opt).version,
        "params": opt.key_params(),
        **prob.spec(),
        "iterations": exp.iterations,
        "max_evals": exp.max_evals_for(prob.dim),
        **({"stop_at": exp.stop_at(prob), "stop": STOP_RULE} if exp.stop_at_target else {}),
        "pop_size": exp.pop_size,
        "seed": int(seed),
        "numerics": numerics.fingerprint(),
    }


def run_key(spec: dict) -> str:
    """A stable hash of a run spec (canonical JSON, SHA-256, 32 hex digits)."""
    text = json.dumps(spec, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:32]
