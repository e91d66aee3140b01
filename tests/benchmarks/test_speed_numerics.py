"""What the numerics profile costs (pytest-benchmark): the transcendental-heavy cells with and without it.

``python -m pytest tests/benchmarks/test_speed_numerics.py``: SSA, WOA and AEDBO on f1, HHO on f5 and
f11, DBO on f12 and PSO on f9 (100 seeds, 500 iterations each), in a subprocess under the default
profile and in one with NumPy's dispatch unrestricted (``NPY_DISABLE_CPU_FEATURES=""``), the two
interleaved round by round. Both must give the same bits on a CPU without AVX512, where the profile
changes no kernel; on an AVX512 CPU the timing difference is what SVML's kernels would have saved, and
the bits differ (which is why the profile exists). The ratio of the two goes to ``extra_info``; nothing
asserts on seconds.
"""

import json
import os
import statistics
import subprocess
import sys

from harness.run import numerics
from tests.conftest import ROOT

CELLS = [("SSA", "f1"), ("WOA", "f1"), ("AEDBO", "f1"), ("HHO", "f5"), ("HHO", "f11"), ("DBO", "f12"), ("PSO", "f9")]
PROBE = """
import hashlib, json, time
from harness import minimize
from harness.run import numerics
out, bits = {}, hashlib.sha256()
for algorithm, function in %r:
    minimize(algorithm, function, seeds=range(2), iterations=2)
    start = time.perf_counter()
    r = minimize(algorithm, function, seeds=range(100), iterations=500)
    out[algorithm + "/" + function] = time.perf_counter() - start
    bits.update(r.best_f.tobytes() + r.trace.tobytes())
print(json.dumps({"fingerprint": numerics.fingerprint(), "bits": bits.hexdigest(), "seconds": out}))
""" % CELLS


def probe(unrestricted: bool) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in numerics.ENVIRONMENT}
    if unrestricted:
        env.update({name: "" for name in numerics.ENVIRONMENT})
    env["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, cwd=ROOT, check=True)
    return json.loads(proc.stdout.splitlines()[-1])


def test_profile_against_unrestricted_dispatch(benchmark):
    rounds = {"profile": [], "unrestricted": []}

    def setup():  # the unrestricted side, untimed, just before each timed round of the profile's
        rounds["unrestricted"].append(probe(unrestricted=True))
        return (), {}

    benchmark.pedantic(lambda: rounds["profile"].append(probe(unrestricted=False)), setup=setup, rounds=3)
    cells = list(rounds["profile"][0]["seconds"])
    median = {side: {c: statistics.median(r["seconds"][c] for r in runs) for c in cells} for side, runs in rounds.items()}
    benchmark.extra_info.update(
        profile=rounds["profile"][0]["fingerprint"], unrestricted=rounds["unrestricted"][0]["fingerprint"],
        ratio_per_cell={c: median["profile"][c] / median["unrestricted"][c] for c in cells},
        ratio_total=sum(median["profile"].values()) / sum(median["unrestricted"].values()))
    if "X86_V4" not in rounds["unrestricted"][0]["fingerprint"]:  # no AVX512 here: the same kernels, same bits
        assert len({r["bits"] for runs in rounds.values() for r in runs}) == 1
