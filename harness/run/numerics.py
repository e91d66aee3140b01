"""The numerics profile: what makes the same seed give the same bits on another x86-64 machine.

Arithmetic (+, -, *, /, sqrt) is IEEE-exact everywhere; transcendental functions are not. Two layers
pick an implementation by the CPU they run on:

- **NumPy's SIMD dispatch.** NumPy 2.x is built for ``X86_V2`` and dispatches some loops at run time
  to ``X86_V3`` (AVX2/FMA), ``X86_V4`` (AVX512) or ``AVX512_ICL``/``AVX512_SPR`` kernels. On AVX512
  machines float64 ``exp``/``log`` (AVX512F) and ``sin``/``cos``/``tan``/``pow`` (AVX512_SKX, SVML)
  run SIMD kernels whose last bits differ from the scalar libm that every other x86-64 machine calls:
  the cause of the 1,711 runs of ``paper-table2`` that differed between an Intel Xeon and an AMD EPYC.
  Below AVX512 the float64 transcendentals are scalar libm at every level (``X86_V2`` and ``X86_V3``
  give the same bits; ``tests/test_numerics.py``).
- **glibc's libm.** ``exp``, ``log``, ``pow``, ``sin``, ``cos``, ``tan`` are resolved once per
  process (ifunc) to an FMA variant on CPUs with FMA and AVX2 (x86-64-v3: Intel since Haswell, AMD
  since Zen) and to an SSE2 variant otherwise; the two differ in the last bit on a few inputs in a
  million, so an x86-64-v2 machine cannot give the numbers of a v3 one.

The profile (:data:`ENVIRONMENT`, applied by :func:`apply` before NumPy is imported, which
``import harness`` does first thing) caps NumPy's dispatch at ``X86_V3``, pins OpenBLAS's kernels to
Haswell's (the same on every AVX2 CPU; BLAS serves only the exact solvers' small products) and keeps
numba off Intel's SVML. Spawned workers inherit it through the environment; remote Dask workers must
be started with it (``docs/distributed.md``), and the client checks theirs before it submits.

What a process really runs with is :func:`current`: the NumPy dispatch targets in use, the libm
variant, and the versions of what computes (NumPy, numba). Its :func:`fingerprint` is part of every
run key, so runs made under different numerics never share a key, and the store refuses to mix them.
"""

from __future__ import annotations

import functools
import os
import platform
import sys

#: The profile's environment. NumPy's names of the levels above X86_V3 (2.x groups and 1.x features:
#: NumPy ignores the ones it does not know).
ENVIRONMENT = {
    "NPY_DISABLE_CPU_FEATURES": ("X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX "
                                 "AVX512_CLX AVX512_CNL"),
    "OPENBLAS_CORETYPE": "Haswell",
    "NUMBA_DISABLE_INTEL_SVML": "1",
}
#: CPU flags (``/proc/cpuinfo``) that select glibc's FMA variants of the transcendentals.
V3_FLAGS = ("avx2", "fma")


class NumericsError(RuntimeError):
    """Runs made under different numerics profiles were about to be mixed."""


@functools.lru_cache(maxsize=1)
def cpuinfo() -> dict[str, str]:
    """The first processor's fields of ``/proc/cpuinfo`` (empty where there is none)."""
    fields: dict[str, str] = {}
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if not line.strip():
                    break
                name, _, value = line.partition(":")
                fields.setdefault(name.strip(), value.strip())
    except OSError:
        pass
    return fields


def cpu_model() -> str:
    """The CPU's model name (``platform``'s guess where the kernel does not say)."""
    return cpuinfo().get("model name") or platform.processor() or platform.machine()


def cpu_flags() -> frozenset[str]:
    """The CPU's feature flags as the kernel reports them (empty where /proc/cpuinfo is not there)."""
    return frozenset(cpuinfo().get("flags", "").split())


def apply(environ=os.environ) -> bool:
    """Set the profile's variables that are not set yet (an explicit setting wins and shows in
    :func:`current`). False if NumPy was already imported, so its dispatch is no longer the profile's
    to choose (the fingerprint then says what it is)."""
    for name, value in ENVIRONMENT.items():
        if name == "OPENBLAS_CORETYPE" and not set(V3_FLAGS) <= cpu_flags():
            continue  # Haswell kernels need AVX2; without it OpenBLAS keeps its own choice
        environ.setdefault(name, value)
    return "numpy" not in sys.modules


def _libm() -> str:
    """``glibc 2.36 fma``: the C library and the variant of its transcendentals this CPU selects."""
    name, version = platform.libc_ver()
    if name != "glibc":
        return f"{name or 'unknown libc'} {version}".strip()
    tunables = os.environ.get("GLIBC_TUNABLES", "")
    masked = any(f"-{flag}" in tunables for flag in ("AVX2", "FMA"))
    variant = "fma" if set(V3_FLAGS) <= cpu_flags() and not masked else "no-fma"
    return f"glibc {version} {variant}"


def _numpy_dispatch() -> list[str]:
    """NumPy's run-time dispatch targets in use (compiled in, supported by the CPU, not disabled)."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:  # NumPy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    return [target for target in __cpu_dispatch__ if __cpu_features__.get(target)]


@functools.lru_cache(maxsize=1)
def current() -> dict:
    """The numerics this process runs with (see the module docstring)."""
    import numpy

    try:
        from importlib.metadata import version

        numba = version("numba")
    except Exception:  # noqa: BLE001 - numba missing or unreadable: say so
        numba = "not installed"
    return {
        "machine": platform.machine(),
        "numpy": numpy.__version__,
        "numpy_dispatch": _numpy_dispatch(),
        "libm": _libm(),
        "numba": numba,
        "openblas_coretype": os.environ.get("OPENBLAS_CORETYPE", "auto"),
    }


def fingerprint(profile: dict | None = None) -> str:
    """One line naming the numerics, e.g. ``x86_64 numpy 2.4.6 [X86_V3] glibc 2.36 fma numba 0.68.1
    openblas Haswell``."""
    p = current() if profile is None else profile
    return (f"{p['machine']} numpy {p['numpy']} [{' '.join(p['numpy_dispatch']) or 'baseline'}] {p['libm']} "
            f"numba {p['numba']} openblas {p['openblas_coretype']}")


def check_same(theirs: str, ours: str, theirs_are: str, ours_are: str) -> None:
    """A one-line :class:`NumericsError` naming both fingerprints if ``theirs`` is not ``ours``."""
    if theirs != ours:
        raise NumericsError(f"{theirs_are} under numerics '{theirs}' and {ours_are} under '{ours}': runs of "
                            "different numerics profiles do not mix (use another store, or the same environment; "
                            "docs/architecture.md)")
