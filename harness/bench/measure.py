"""The machine a measurement was made on, and the timers every part of the bench shares."""

from __future__ import annotations

import datetime
import gc
import math
import os
import platform
import subprocess
import time
from importlib import metadata
from pathlib import Path

import numpy as np

from harness.run.numerics import cpu_model


def machine() -> dict:
    """The machine and versions a measurement was made on."""
    cpu = cpu_model()
    memory = None
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
        memory = round(pages * size / 2**30, 1)
    except (ValueError, OSError, AttributeError):
        pass
    versions = {"python": platform.python_version()}
    for name in ("numpy", "scipy", "mealpy", "beetlebench"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    versions["numpy"] = np.__version__
    if versions["beetlebench"] is None:  # run from a checkout, not installed: the version in pyproject.toml
        try:
            import tomllib

            pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
            versions["beetlebench"] = tomllib.loads(pyproject.read_text())["project"]["version"] + " (checkout)"
        except (OSError, KeyError, ValueError):
            pass
    return {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "platform": platform.platform(),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "memory_gib": memory,
        "load_average": load_average(),
        "versions": versions,
        "commit": commit(),
    }


def load_average():
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:
        return None


def commit():
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=10,
                             cwd=here, check=False)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True,
                               timeout=10, cwd=here, check=False)
        return out.stdout.strip() + ("+changes" if dirty.stdout.strip() else "") if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def timed(fn, *args, **kwargs):
    """``(result, wall seconds, CPU seconds)`` of one call, after a garbage collection."""
    gc.collect()
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - wall, time.process_time() - cpu


def streaming_pass(R: int, N: int, D: int, repeats: int = 50) -> float:
    """Seconds of one streaming pass over (R, N, D): ``c = a + b``, two arrays read, one written."""
    a, b = np.random.default_rng(0).random((2, R, N, D))
    c = np.empty_like(a)
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        np.add(a, b, out=c)
        best = min(best, time.perf_counter() - start)
    return best
