"""Part 4 (``--paper``): the wall time of ``beetlebench run`` on the paper's experiments, fresh store."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from harness.bench.measure import load_average
from harness.bench.settings import PAPER_EXPERIMENTS


def paper_timings(names=PAPER_EXPERIMENTS, workers: int | None = None, log=None) -> list[dict]:
    """Wall time of ``beetlebench run NAME`` on a fresh store, default local executor, in a subprocess."""
    log = log or (lambda *_: None)
    rows = []
    root = Path(__file__).resolve().parents[2]
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(root)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            store = Path(tmp) / f"{name}.sqlite"
            cmd = [sys.executable, "-m", "harness.cli", "run", name, "--store", str(store), "--no-progress"]
            if workers:
                cmd += ["--workers", str(workers)]
            load = load_average()
            start = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
            wall = time.perf_counter() - start
            line = (proc.stdout.strip().splitlines() or [""])[-1]
            rows.append({"experiment": name, "wall_s": wall, "status": proc.returncode, "summary": line,
                         "command": "beetlebench run " + name + " --store FRESH.sqlite --no-progress",
                         "load_before": load, "load_after": load_average()})
            log(f"  {name}: {wall:.1f} s ({line})")
    return rows
