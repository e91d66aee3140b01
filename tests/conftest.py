"""Shared fixtures: running the CLI in a subprocess, and a tiny plugin package installed beside it."""

import harness  # noqa: F401  (first: applies the numerics profile before anything imports NumPy)

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

PLUGIN = '''
"""A tiny third-party package that adds optimizers and problems to beetlebench through entry points."""

import dataclasses

import numpy as np

from optimizers import Optimizer
from problems import Function


@dataclasses.dataclass(frozen=True)
class PluginRandom(Optimizer):
    """Uniform random sampling; keeps nothing but what the harness records."""

    version = "1"
    spread: float = 1.0

    def init(self, ctx):
        return ctx.evaluate(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim))

    def step(self, ctx, state):
        return ctx.evaluate(ctx.rng.uniform(ctx.lower, ctx.upper, ctx.pop_size, ctx.dim))


@dataclasses.dataclass(frozen=True)
class Flaky(PluginRandom):
    """Raises on two-dimensional problems, to show a failing run does not stop the others."""

    def step(self, ctx, state):
        if ctx.dim == 2:
            raise RuntimeError("flaky plugin gives up in 2-D")
        return super().step(ctx, state)


@dataclasses.dataclass(frozen=True)
class Killer(PluginRandom):
    """Kills its own worker process (SIGKILL) at iteration 3 on two-dimensional problems."""

    def step(self, ctx, state):
        if ctx.dim == 2 and ctx.t == 3:
            import os, signal

            os.kill(os.getpid(), signal.SIGKILL)
        return super().step(ctx, state)


def bowl(dim):
    """A sphere centred at 0.5 in [-1, 1]^D: a problem factory."""
    return Function(lambda X: ((X - 0.5) ** 2).sum(axis=-1), name="bowl", dim=dim, lower=-1.0, upper=1.0,
                    optimum=0.0, minimiser=np.full(dim, 0.5), title="Bowl")


bowl.default_dim = 3
bowl.title = "a bowl centred at 0.5"


def _tilted(dim):
    return Function(lambda X: np.abs(X - 0.25).sum(axis=-1), name="tilted", dim=dim, lower=-1.0, upper=1.0,
                    optimum=0.0, minimiser=np.full(dim, 0.25))


def _not_a_problem(dim):
    return "not a problem"


#: A suite: the mapping form of the entry point.
SUITE = {"tiny_f1": bowl, "tiny_f2": _tilted}
#: A suite with a member that does not build a Problem.
BROKEN_SUITE = {"tiny_junk": _not_a_problem}
'''

ENTRY_POINTS = """
[beetlebench.optimizers]
PluginRandom = tinyplug:PluginRandom
Flaky = tinyplug:Flaky
Killer = tinyplug:Killer
Ghost = tinyplug_missing_module:Nothing

[beetlebench.problems]
bowl = tinyplug:bowl
tinysuite = tinyplug:SUITE
junksuite = tinyplug:BROKEN_SUITE
Shattered = tinyplug_missing_module:nothing
"""


def cli_env(extra_path=None) -> dict:
    env = dict(os.environ)
    paths = [str(p) for p in (extra_path, ROOT) if p]
    env["PYTHONPATH"] = os.pathsep.join(paths + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    return env


def run_cli(*args, cwd, extra_path=None, check=None, timeout=600):
    """``beetlebench ARGS`` in a subprocess; returns the CompletedProcess."""
    proc = subprocess.run([sys.executable, "-m", "harness.cli", *map(str, args)], cwd=cwd, env=cli_env(extra_path),
                          capture_output=True, text=True, timeout=timeout)
    if check is not None:
        assert proc.returncode == check, f"exit {proc.returncode}\nstdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    return proc


@pytest.fixture(scope="session")
def plugin_site(tmp_path_factory) -> Path:
    """The tiny plugin package installed into its own site folder, laid out as an installer does:
    the module plus a ``.dist-info`` with METADATA and entry_points.txt (what pip writes)."""
    site = tmp_path_factory.mktemp("plugin") / "site"
    (site / "tinyplug").mkdir(parents=True)
    (site / "tinyplug" / "__init__.py").write_text(textwrap.dedent(PLUGIN))
    info = site / "tinyplug-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: tinyplug\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(textwrap.dedent(ENTRY_POINTS).lstrip())
    (info / "RECORD").write_text("")
    return site


def write_experiment(path: Path, algorithms, problems, seeds=(0, 1, 2), iterations=20, pop_size=30, name=None):
    algs = "\n".join(f'[[algorithms]]\nname = "{a}"\n' for a in algorithms)
    probs = ", ".join(f'"{p}"' for p in problems)
    path.write_text(
        f'name = "{name or path.stem}"\ndescription = "test"\nseeds = {list(seeds)}\npop_size = {pop_size}\n'
        f"problems = [{probs}]\n\n[budget]\niterations = {iterations}\n\n{algs}"
    )
    return path
