"""What the numerics profile costs (pytest-benchmark): the transcendental-heavy cells with and without it.

``python -m pytest tests/benchmarks/test_speed_numerics.py``: SSA, WOA and AEDBO on f1, HHO on f5 and
f11, DBO on f12 and PSO on f9 (100 seeds, 500 iterations each), in a subprocess under the default
profile and in one with NumPy's dispatch unrestricted (``NPY_DISABLE_CPU_FEATURES=""``), the two
interleaved round by round (``tests.test_numerics.probe``). Both must give the same bits on a CPU
without AVX512, where the profile changes no kernel; on an AVX512 CPU the timing difference is what
SVML's kernels would have saved, and the bits differ (which is why the profile exists). The ratio of
the two goes to ``extra_info``; nothing asserts on seconds.
"""

import statistics

from harness.run import numerics
from tests.test_numerics import probe

CELLS = [("SSA", "f1"), ("WOA", "f1"), ("AEDBO", "f1"), ("HHO", "f5"), ("HHO", "f11"), ("DBO", "f12"), ("PSO", "f9")]
UNRESTRICTED = {name: "" for name in numerics.ENVIRONMENT}


def test_profile_against_unrestricted_dispatch(benchmark):
    rounds = {"profile": [], "unrestricted": []}

    def setup():  # the unrestricted side, untimed, just before each timed round of the profile's
        rounds["unrestricted"].append(probe(UNRESTRICTED, CELLS, seeds=100, iterations=500))
        return (), {}

    benchmark.pedantic(lambda: rounds["profile"].append(probe({}, CELLS, seeds=100, iterations=500)), setup=setup,
                       rounds=3)
    cells = list(rounds["profile"][0]["seconds"])
    median = {side: {c: statistics.median(r["seconds"][c] for r in runs) for c in cells} for side, runs in rounds.items()}
    benchmark.extra_info.update(
        profile=rounds["profile"][0]["fingerprint"], unrestricted=rounds["unrestricted"][0]["fingerprint"],
        ratio_per_cell={c: median["profile"][c] / median["unrestricted"][c] for c in cells},
        ratio_total=sum(median["profile"].values()) / sum(median["unrestricted"].values()))
    if "X86_V4" not in rounds["unrestricted"][0]["fingerprint"]:  # no AVX512 here: the same kernels, same bits
        assert all(r["bits"] == rounds["profile"][0]["bits"] for runs in rounds.values() for r in runs)
