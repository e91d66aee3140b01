"""The numerics profile: the same bits at any NumPy dispatch level up to X86_V3, and honest keys.

The subprocess test runs the cells whose numbers differed between an AVX512 Intel Xeon and an
X86_V3 AMD EPYC (the ones whose algorithm or function calls exp, log, sin, cos, tan or pow) under
the default profile and with every NumPy dispatch target above the baseline disabled: both must
give the same bits (on an AVX512 machine the default profile is what removes the difference).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from harness.run import experiment, numerics
from harness.run.executors import check_workers
from harness.run.numerics import NumericsError
from harness.run.store import Store
from tests.conftest import ROOT
from tests.test_store import record as stored_record

CELLS = [("SSA", "f1"), ("WOA", "f1"), ("AEDBO", "f1"), ("HHO", "f2"), ("GWO", "f6"), ("SSA", "f9"), ("DBO", "f11"),
         ("HHO", "f12"), ("PSO", "f12"), ("WOA", "f5")]
PROBE = """
import hashlib, json, sys, time
from harness import minimize
from harness.run import numerics
cells, seeds, iterations = json.loads(sys.argv[1])
out = {"fingerprint": numerics.fingerprint(), "bits": {}, "seconds": {}}
for algorithm, function in cells:
    minimize(algorithm, function, seeds=range(2), iterations=2)  # warm-up: imports, compiled kernels
    start = time.perf_counter()
    r = minimize(algorithm, function, seeds=range(seeds), iterations=iterations)
    out["seconds"][algorithm + "/" + function] = time.perf_counter() - start
    out["bits"][algorithm + "/" + function] = [[float(v).hex() for v in r.best_f],
                                               hashlib.sha256(r.trace.tobytes()).hexdigest()]
print(json.dumps(out))
"""


def probe(extra_env: dict, cells=CELLS, seeds: int = 3, iterations: int = 150) -> dict:
    """``cells`` run in a fresh process whose environment is this one's without the profile, plus
    ``extra_env``: its fingerprint, each cell's best values (hex) and trace hash, and its seconds."""
    env = {k: v for k, v in os.environ.items() if k not in numerics.ENVIRONMENT}
    env.update(extra_env, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-c", PROBE, json.dumps([cells, seeds, iterations])], env=env,
                          capture_output=True, text=True, timeout=1200, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.splitlines()[-1])


@pytest.mark.slow
def test_transcendental_cells_give_the_same_bits_with_every_dispatch_level_above_the_baseline_disabled():
    default = probe({})
    baseline = probe({"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR AVX2 FMA3 AVX F16C "
                                                  + numerics.ENVIRONMENT["NPY_DISABLE_CPU_FEATURES"]})
    assert "[baseline]" in baseline["fingerprint"]  # the variable took effect in that process...
    assert default["fingerprint"] == numerics.fingerprint()  # ...and the default one is this profile
    assert default["bits"] == baseline["bits"]


def test_the_profile_is_applied_before_numpy_and_respects_an_explicit_setting(monkeypatch):
    env = {"OPENBLAS_CORETYPE": "Zen"}
    assert numerics.apply(env) is False  # NumPy is imported in this process: too late for its dispatch
    assert env["OPENBLAS_CORETYPE"] == "Zen" and env["NUMBA_DISABLE_INTEL_SVML"] == "1"
    assert "X86_V4" in env["NPY_DISABLE_CPU_FEATURES"].split()
    profile = numerics.current()
    assert profile["numpy_dispatch"] and "X86_V4" not in profile["numpy_dispatch"]
    assert profile["libm"].startswith("glibc") and profile["libm"].split()[-1] in ("fma", "no-fma")


def test_the_numerics_are_part_of_every_run_key(monkeypatch):
    exp = experiment.load("smoke")
    spec = experiment.run_spec(exp.algorithms[0], exp.problems[0], exp, 0)
    assert spec["numerics"] == numerics.fingerprint()
    other = dict(numerics.current(), numpy_dispatch=["X86_V3", "X86_V4"])
    monkeypatch.setattr(numerics, "current", lambda: other)
    moved = experiment.run_spec(exp.algorithms[0], exp.problems[0], exp, 0)
    assert "X86_V4" in moved["numerics"] and experiment.run_key(moved) != experiment.run_key(spec)


def record(key: str, fingerprint: str) -> dict:
    return stored_record(key + "0", versions={"numerics": fingerprint})


def test_a_store_refuses_runs_of_another_profile_and_merge_refuses_a_store_of_one(tmp_path):
    ours, theirs = numerics.fingerprint(), numerics.fingerprint().replace("fma", "no-fma")
    with Store(tmp_path / "a.sqlite") as store:
        store.put([record("k1", ours)])
        assert store.numerics == ours
        with pytest.raises(NumericsError, match="these runs were made under numerics .*no-fma.* and the runs of"):
            store.put([record("k2", theirs)])
        with pytest.raises(NumericsError, match="several numerics profiles"):
            store.put([record("k3", ours), record("k4", theirs)])
        assert len(store) == 1
    with Store(tmp_path / "b.sqlite") as other:
        other.put([record("k5", theirs)])
    with Store(tmp_path / "a.sqlite") as store:
        with pytest.raises(NumericsError, match="the runs of .*b.sqlite were made under"):
            store.merge([tmp_path / "b.sqlite"])
        assert len(store) == 1


def test_a_cluster_with_a_worker_of_another_profile_is_refused():
    ours = numerics.fingerprint()
    check_workers({"tcp://a:1": ours, "tcp://b:2": ours})
    with pytest.raises(NumericsError, match="Dask worker tcp://b:2 runs under numerics"):
        check_workers({"tcp://a:1": ours, "tcp://b:2": ours.replace("[X86_V3]", "[X86_V3 X86_V4]")})
