"""Trajectory experiments as data: scenarios x controllers x seeds, with the loop settings.

```toml
kind = "trajectory"                    # tells it from the benchmark experiments
name = "paper-trajectory"
description = "..."
scenarios = ["posture1", "posture2"]   # or tables: {name = "posture3", start = [-5000, -10000]}
seeds = { start = 0, count = 20 }      # the metaheuristics' seeds (or a list)
duration = 300                         # seconds of closed loop (a multiple of Ts)
horizon = 10                           # Np
reference = "IPOPT-NMPC"               # solves the visited states, for the optimality gap ("" for none)
reference_every = 1                    # k: the reference solves the states of steps 0, k, 2k, ... (default 1)
warm_start = "evaluate"                # the previous plan, shifted: "evaluate" it first or "inject" it
                                       # into the metaheuristics' initial population
segment_samples = 10                   # points per step checked for collisions

[budget]                               # per step, for the metaheuristics
iterations = 50
pop_size = 30

[model]                                # the tracking-error model (optional; default eq53)
name = "eq53"
params = { alpha_se_deg = 0.08 }

[cost]                                 # problems.trajectory.Cost fields (optional)
margin = 500.0

[[controllers]]
name = "AEDBO"                         # a registered optimizer, metaheuristic or exact
label = "AEDBO"                        # its name in reports (default: name)
params = {}                            # overrides of its defaults (optional)
# seeds = [0]                          # default: the experiment's seeds, or its first seed for an
                                       # exact solver (they are deterministic)
```

As for benchmark experiments, a controller that is not registered is kept as *missing*: reported,
never silently dropped.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import optimizers
import optimizers.exact  # noqa: F401  (registers the exact solvers)
from harness.run import experiment, numerics
from harness.run.experiment import ExperimentError, run_key, seeds_from_toml
from harness.run.loop import check_seeds
from harness.trajectory.loop import WARM_STARTS
from problems import trajectory

KIND = "trajectory"


@dataclasses.dataclass(frozen=True)
class ControllerSpec:
    label: str
    name: str
    params: dict
    seeds: tuple[int, ...]

    def build(self):
        return optimizers.get(self.name, **self.params)

    @property
    def kind(self) -> str:
        return type(self.build()).kind


@dataclasses.dataclass(frozen=True)
class ScenarioSpec:
    name: str
    start: tuple[float, float] | None = None

    def build(self) -> trajectory.Scenario:
        sc = trajectory.scenario(self.name)
        return sc if self.start is None else sc.with_start(*self.start)

    @property
    def label(self) -> str:
        return self.name if self.start is None else f"{self.name}@({self.start[0]:g},{self.start[1]:g})"


@dataclasses.dataclass(frozen=True)
class LoopSettings:
    """Everything of the closed loop but the controller, the scenario and the seed."""

    duration: float = 300.0
    horizon: int = 10
    iterations: int = 50
    pop_size: int = 30
    model: str = "eq53"
    model_params: dict = dataclasses.field(default_factory=dict)
    cost: dict = dataclasses.field(default_factory=dict)
    reference: str | None = "IPOPT-NMPC"
    reference_every: int = 1  # k: the reference solves every k-th visited state (harness.trajectory.loop)
    segment_samples: int = 10
    warm_start: str = "evaluate"  # or "inject" (harness.trajectory.loop)

    def model_instance(self):
        return trajectory.error_model(self.model, **self.model_params)

    def cost_instance(self) -> trajectory.Cost:
        return trajectory.Cost(**self.cost)

    def validate(self) -> None:
        trajectory.HorizonProblem("posture1", self.horizon, self.model_instance(), self.cost_instance())
        for label, value in (("iterations", self.iterations), ("pop_size", self.pop_size),
                             ("segment_samples", self.segment_samples), ("reference_every", self.reference_every)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ExperimentError(f"{label} must be a positive integer, got {value!r}")
        if isinstance(self.duration, bool) or not isinstance(self.duration, (int, float)) or self.duration <= 0:
            raise ExperimentError(f"duration must be a positive number of seconds, got {self.duration!r}")
        if self.warm_start not in WARM_STARTS:
            raise ExperimentError(f"warm_start must be one of {', '.join(WARM_STARTS)}, got {self.warm_start!r}")


@dataclasses.dataclass(frozen=True)
class TrajectoryExperiment:
    name: str
    description: str
    scenarios: tuple[ScenarioSpec, ...]
    controllers: tuple[ControllerSpec, ...]
    missing: tuple[ControllerSpec, ...]
    settings: LoopSettings
    source: str

    kind = KIND

    def with_seeds(self, seeds) -> "TrajectoryExperiment":
        """The metaheuristics on other seeds (the exact solvers on the first of them)."""
        seeds = check_seeds(seeds)
        return dataclasses.replace(self, controllers=tuple(
            dataclasses.replace(c, seeds=seeds if c.kind != "exact" else seeds[:1]) for c in self.controllers))

    def shard(self, i: int, n: int) -> "TrajectoryExperiment":
        """The ``i``-th (1-based) of ``n`` disjoint, covering slices of the runs (``--shard I/N``): each
        controller on every n-th of its own seeds from the i-th (:func:`harness.run.experiment.shard`), an
        exact solver's as the experiment defines them too; a controller with no seed in the slice (an exact
        solver on one seed, in shards 2..N) is left out of it. A slice with no runs at all is an error."""
        experiment.shard(max((c.seeds for c in self.controllers), key=len, default=()), i, n)
        return dataclasses.replace(self, controllers=tuple(
            dataclasses.replace(c, seeds=c.seeds[i - 1 :: n]) for c in self.controllers if c.seeds[i - 1 :: n]))

    def with_settings(self, **changes) -> "TrajectoryExperiment":
        settings = dataclasses.replace(self.settings, **changes)
        settings.validate()
        return dataclasses.replace(self, settings=settings)


def builtin_names() -> list[str]:
    """The trajectory experiments shipped with the package."""
    return experiment.builtin_names(KIND)


def load(name_or_path: str) -> TrajectoryExperiment:
    """A built-in trajectory experiment by name, or a TOML file by path."""
    return parse(*experiment.source(name_or_path, KIND))


def parse(text: str, origin: str = "<string>") -> TrajectoryExperiment:
    """A :class:`TrajectoryExperiment` from TOML text; every error names ``origin``."""
    return experiment.build_from_toml(_build, text, origin)


DEFAULT_CONTROLLERS = ("DBO", "IPOPT-NMPC")


def for_scenario(name: str, controllers=DEFAULT_CONTROLLERS, start: tuple[float, float] | None = None
                 ) -> TrajectoryExperiment:
    """A one-scenario experiment (``trajectory-NAME``), validated as any experiment file is."""
    trajectory.scenario(name)
    names = [c.strip() for c in controllers if c.strip()]
    if not names:
        raise ExperimentError("no controllers; name registered optimizers, e.g. DBO,IPOPT-NMPC")
    for controller in names:
        optimizers.get(controller)  # an unknown name is an error here, not a missing column
    entry = {"name": name} if start is None else {"name": name, "start": [float(v) for v in start]}
    text = "\n".join([
        f'kind = "{KIND}"', f'name = "trajectory-{name}"',
        "scenarios = [{" + ", ".join(f"{k} = {json.dumps(v)}" for k, v in entry.items()) + "}]",
        *(f"[[controllers]]\nname = {json.dumps(c)}" for c in names),
    ])
    return parse(text, origin=f"trajectory {name}")


def select(name: str, *, controllers=None, seeds=None, start: tuple[float, float] | None = None,
           no_reference: bool = False, **settings) -> TrajectoryExperiment:
    """A scenario (``posture1``..) or a trajectory experiment (name or FILE.toml), narrowed and changed.

    ``controllers``: the registered optimizers of a scenario run (default :data:`DEFAULT_CONTROLLERS`),
    or the labels kept of an experiment's; ``seeds``: other seeds; ``start``: another UAV start
    (a scenario only); ``no_reference``: no IPOPT solve of the visited states; ``settings``:
    :class:`LoopSettings` fields to change (None leaves one as is).
    """
    if name in trajectory.available():
        exp = for_scenario(name, DEFAULT_CONTROLLERS if controllers is None else controllers, start)
    else:
        known = builtin_names() + experiment.builtin_names("benchmark")  # load() names the wrong kind
        if not (name in known or name.endswith(".toml") or Path(name).exists()):
            raise trajectory.UnknownScenarioError(
                f"unknown scenario or trajectory experiment {name!r}; scenarios: {', '.join(trajectory.available())}; "
                f"experiments: {', '.join(builtin_names())} (or a FILE.toml)")
        if start is not None:
            raise ExperimentError("a start applies to a scenario, not to an experiment")
        exp = load(name)
        if controllers is not None:
            wanted = {c.strip() for c in controllers}
            unknown = wanted - {c.label for c in exp.controllers + exp.missing}
            if unknown:
                raise ExperimentError(f"{exp.name} has no controller(s) {', '.join(sorted(unknown))}")
            exp = dataclasses.replace(exp, controllers=tuple(c for c in exp.controllers if c.label in wanted))
    if seeds is not None:
        exp = exp.with_seeds(seeds)
    changes = {k: v for k, v in settings.items() if v is not None}
    if no_reference:
        changes["reference"] = None
    return exp.with_settings(**changes) if changes else exp


_KEYS = {"kind", "name", "description", "scenarios", "seeds", "duration", "horizon", "reference", "reference_every",
         "segment_samples", "warm_start", "budget", "model", "cost", "controllers"}


def _build(data: dict, text: str, origin: str) -> TrajectoryExperiment:
    if data.get("kind") != KIND:
        raise ExperimentError(f"{origin}: not a trajectory experiment (needs kind = \"{KIND}\")")
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise ExperimentError(f"{origin}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(_KEYS))}")
    for key in ("scenarios", "controllers"):
        if not isinstance(data.get(key), list) or not data[key]:
            raise ExperimentError(f"{origin}: [{key}] must be a non-empty list")
    budget = data.get("budget", {})
    if not isinstance(budget, dict) or not set(budget) <= {"iterations", "pop_size"}:
        raise ExperimentError(f"{origin}: [budget] takes iterations and pop_size, got {budget!r}")
    model = data.get("model", {})
    if not isinstance(model, dict) or not set(model) <= {"name", "params"}:
        raise ExperimentError(f"{origin}: [model] takes name and params, got {model!r}")
    reference = data.get("reference", "IPOPT-NMPC") or None
    settings = LoopSettings(
        duration=data.get("duration", 300.0), horizon=data.get("horizon", 10),
        iterations=budget.get("iterations", 50), pop_size=budget.get("pop_size", 30),
        model=model.get("name", "eq53"), model_params=dict(model.get("params", {})), cost=dict(data.get("cost", {})),
        reference=reference, reference_every=data.get("reference_every", 1), segment_samples=data.get("segment_samples", 10),
        warm_start=data.get("warm_start", "evaluate"),
    )
    settings.validate()
    if reference is not None:
        optimizers.get(reference)
    seeds = check_seeds(seeds_from_toml(data.get("seeds", {"start": 0, "count": 20})))
    registered = set(optimizers.available())
    controllers, missing = [], []
    for item in data["controllers"]:
        spec = _controller(item, seeds)
        if spec.name not in registered:
            missing.append(spec)
            continue
        if spec.kind == "exact" and "seeds" not in (item if isinstance(item, dict) else {}):
            spec = dataclasses.replace(spec, seeds=seeds[:1])
        controllers.append(spec)
    labels = [c.label for c in controllers + missing]
    if len(set(labels)) != len(labels):
        raise ExperimentError(f"{origin}: controller labels must be unique, got {labels}")
    scenarios = tuple(_scenario(item) for item in data["scenarios"])
    for sc in scenarios:
        problem = trajectory.HorizonProblem(sc.build(), settings.horizon, settings.model_instance(),
                                            settings.cost_instance())
        for ctrl in controllers:
            if not ctrl.build().supports(problem):
                raise ExperimentError(f"{origin}: controller {ctrl.label!r} does not support the horizon problem "
                                      f"of {sc.label}")
    return TrajectoryExperiment(str(data.get("name", Path(origin).stem)), str(data.get("description", "")),
                                scenarios, tuple(controllers), tuple(missing), settings, text)


def _controller(item, seeds) -> ControllerSpec:
    if isinstance(item, str):
        item = {"name": item}
    if not isinstance(item, dict) or "name" not in item or not set(item) <= {"name", "label", "params", "seeds"}:
        raise ExperimentError(f"a controller entry takes name, label, params and seeds, got {item!r}")
    spec = ControllerSpec(str(item.get("label", item["name"])), str(item["name"]), dict(item.get("params", {})),
                          check_seeds(seeds_from_toml(item["seeds"])) if "seeds" in item else seeds)
    if spec.name in optimizers.available():
        spec.build()  # validates the parameters now, not in a worker
    return spec


def _scenario(item) -> ScenarioSpec:
    if isinstance(item, str):
        return ScenarioSpec(item)
    if not isinstance(item, dict) or "name" not in item or not set(item) <= {"name", "start"}:
        raise ExperimentError(f"a scenario entry takes name and start, got {item!r}")
    start = item.get("start")
    if start is not None and (not isinstance(start, list) or len(start) != 2):
        raise ExperimentError(f"a scenario's start is [x, y] in metres, got {start!r}")
    return ScenarioSpec(str(item["name"]), None if start is None else (float(start[0]), float(start[1])))


# -- runs and their keys ---------------------------------------------------


def scenario_spec(sc: trajectory.Scenario) -> dict:
    """The data of a scenario that decides a run's numbers."""
    data = dataclasses.asdict(sc)
    for label in ("title", "paper", "optimum_deg"):
        data.pop(label)
    return data


def run_spec(controller: ControllerSpec, scenario: ScenarioSpec, settings: LoopSettings, seed: int) -> dict:
    """The identity of one closed-loop run: everything that decides its numbers, and nothing else."""
    opt = controller.build()
    spec = {
        "kind": KIND, "implementation": type(opt).implementation, "version": type(opt).version,
        "params": opt.key_params(), "scenario": scenario_spec(scenario.build()), "duration": float(settings.duration),
        "horizon": settings.horizon, "model": settings.model, "model_params": settings.model_params,
        "cost": dataclasses.asdict(settings.cost_instance()), "reference": _identity(settings.reference),
        "segment_samples": settings.segment_samples, "seed": int(seed), "numerics": numerics.fingerprint(),
    }
    if type(opt).kind != "exact":
        spec.update(iterations=settings.iterations, pop_size=settings.pop_size)
        if settings.warm_start != "evaluate":  # the default is in no key, so every stored key stays
            spec.update(warm_start=settings.warm_start)
    if settings.reference_every != 1 and settings.reference is not None and opt != optimizers.get(settings.reference):
        spec.update(reference_every=settings.reference_every)  # as warm_start; moot for its own reference
    return spec


def _identity(name: str | None) -> dict | None:
    """A registered optimizer's implementation, version and parameters (None stays None)."""
    if name is None:
        return None
    opt = optimizers.get(name)
    return {"implementation": type(opt).implementation, "version": type(opt).version, "params": opt.key_params()}


def all_runs(exp: TrajectoryExperiment):
    """``(controller, scenario, seed, key, spec)`` for every planned run of ``exp``."""
    out = []
    for ctrl in exp.controllers:
        for sc in exp.scenarios:
            for seed in ctrl.seeds:
                spec = run_spec(ctrl, sc, exp.settings, seed)
                out.append((ctrl, sc, seed, run_key(spec), spec))
    return out
