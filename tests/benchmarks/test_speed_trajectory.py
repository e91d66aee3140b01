"""Speed of the trajectory controllers (pytest-benchmark; `python -m pytest tests/benchmarks`).

Goals (issue 5): IPOPT-NMPC under 5 ms median per step (built once, warm-started); a metaheuristic
step (pop 30, 50 iterations, Np = 10) under 5 ms per seed with 20 seeds in lockstep; and the ratios
metaheuristic / IPOPT of time and objective per step, measured in one run on the same states. The
figures go into extra_info and the report, not into asserts (the machine is shared).
"""

import numpy as np
import pytest

import optimizers
from harness.trajectory.loop import ExactController, MetaheuristicController, closed_loop
from problems import trajectory as tr
from problems.trajectory.namespace import NUMPY

SEEDS = 20
METAHEURISTICS = [name for name in ("AEDBO", "DBO", "PSO", "GWO") if name in optimizers.available()]


class Loop:
    """A closed loop advanced one step per call: the state a controller sees is always a real one."""

    def __init__(self, controller, scenario="posture3", runs=1):
        base = tr.HorizonProblem(scenario)
        self.sc, self.controller, self.k = base.scenario, controller, 0
        self.problem = base.at(np.repeat(base.state, runs, 0), np.repeat(base.target, runs, 0),
                               np.zeros((runs, base.dim)))
        controller.start(self.problem, range(runs))

    def step(self):
        plan = self.controller.plan(self.problem, self.k)
        p = self.problem
        z = plan.controls[:, :2]
        state = np.stack(self.sc.uav.step(NUMPY, tuple(p.state.T), z[:, 0], z[:, 1]), axis=1)
        target = p.target + np.array(self.sc.target.velocity) * self.sc.uav.Ts
        self.problem = p.at(state, target, tr.shifted(plan.controls))
        self.k += 1
        return plan


def test_ipopt_nmpc_step(benchmark):
    """One warm-started IPOPT step of a closed loop in posture 3 (300 steps: transit and steady state)."""
    loop = Loop(ExactController(optimizers.get("IPOPT-NMPC")))
    plans = benchmark.pedantic(loop.step, rounds=300, iterations=1, warmup_rounds=0)
    benchmark.extra_info["iterations_last"] = int(plans.iterations[0])


@pytest.mark.parametrize("name", METAHEURISTICS)
def test_metaheuristic_step_20_seeds_in_lockstep(benchmark, name):
    """One lockstep step of 20 seeds (pop 30, 50 iterations, Np = 10); seconds per seed = mean / 20."""
    loop = Loop(MetaheuristicController(name, 50, 30), runs=SEEDS)
    benchmark.pedantic(loop.step, rounds=20, iterations=1, warmup_rounds=1)
    benchmark.extra_info["ms_per_seed"] = benchmark.stats.stats.mean / SEEDS * 1e3


@pytest.mark.parametrize("name", METAHEURISTICS[:1])
def test_ratio_metaheuristic_to_ipopt_on_the_same_states(benchmark, name):
    """60 s of posture 3 with IPOPT solving every state the metaheuristic visits: time and cost ratios."""
    run = benchmark.pedantic(closed_loop, args=(name, "posture3", range(SEEDS), 60), rounds=1, iterations=1)
    time_ratio = np.median(run.solve_s) / np.median(run.reference_solve_s)
    objective_ratio = run.objective.sum() / run.reference_objective.sum()
    benchmark.extra_info.update(ms_per_seed=float(np.median(run.solve_s) * 1e3),
                                ipopt_ms=float(np.median(run.reference_solve_s) * 1e3),
                                time_ratio=float(time_ratio), objective_ratio=float(objective_ratio))
    assert objective_ratio >= 1 - 1e-3  # IPOPT's local optimum is the reference
