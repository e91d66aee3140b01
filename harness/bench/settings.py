"""What ``beetlebench bench`` measures: :data:`FULL` is the published protocol, :data:`QUICK` a smoke test."""

from __future__ import annotations

import dataclasses
from pathlib import Path

#: The algorithms mealpy 3.0.2 also has, and its classes for them.
MEALPY_CLASSES = {
    "PSO": ("PSO", "OriginalPSO"),
    "FOA": ("FOA", "OriginalFOA"),
    "GWO": ("GWO", "OriginalGWO"),
    "WOA": ("WOA", "OriginalWOA"),
    "HHO": ("HHO", "OriginalHHO"),
    "SSA": ("SSA", "OriginalSSA"),
}
MEALPY_VERSION = "3.0.2"
MEALPY_MISSING = (f"mealpy is not installed, so the comparison with mealpy is skipped: install the extra with "
                  f"pip install 'beetlebench[compare]' (mealpy=={MEALPY_VERSION})")
DEFAULT_OUT = Path("reports") / "performance"
PAPER_EXPERIMENTS = ("paper-table2", "paper-table3")
PARTS = ("costs", "mealpy", "scaling", "overhead")


@dataclasses.dataclass(frozen=True)
class Settings:
    """What to measure; :data:`FULL` is the issue's protocol, :data:`QUICK` a smoke test."""

    algorithms: tuple[str, ...] = tuple(MEALPY_CLASSES)
    functions: tuple[str, ...] = ("f1", "f5", "f12")
    seeds: int = 100
    iterations: int = 500
    pop_size: int = 30
    repeats: int = 3
    # scaling: one size varies, the others stay at the centre
    scaled: tuple[str, ...] = ("DBO", "AEDBO")
    centre: tuple[int, int, int] = (100, 30, 30)
    R_grid: tuple[int, ...] = (1, 10, 100, 1000)
    N_grid: tuple[int, ...] = (30, 100, 1000)
    D_grid: tuple[int, ...] = (10, 30, 100, 1000)
    work: float = 2e8  # R N D T per scaling measurement (T = iterations, between the bounds below)
    min_iterations: int = 5
    max_iterations: int = 200
    memory_iterations: int = 5
    # overhead
    overhead_iterations: int = 200


FULL = Settings()
QUICK = Settings(algorithms=("PSO", "HHO"), functions=("f1",), seeds=10, iterations=20, repeats=1,
                 R_grid=(1, 10), N_grid=(30, 60), D_grid=(10, 30), centre=(10, 30, 30), work=2e6,
                 min_iterations=2, max_iterations=10, memory_iterations=2, overhead_iterations=5)


def choose(quick: bool = False, repeats: int | None = None) -> Settings:
    """:data:`QUICK` or :data:`FULL`, with another number of repeats per measurement."""
    settings = QUICK if quick else FULL
    if repeats is None:
        return settings
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValueError(f"repeats must be at least 1, got {repeats!r}")
    return dataclasses.replace(settings, repeats=repeats)


def parts(text: str | None) -> tuple[str, ...]:
    """The parts named by a comma-separated list (None: all of :data:`PARTS`)."""
    if text is None:
        return PARTS
    chosen = tuple(p.strip() for p in text.split(","))
    unknown = [p for p in chosen if p not in PARTS]
    if unknown:
        raise ValueError(f"unknown part {unknown[0]!r}; the parts are {', '.join(PARTS)}")
    return chosen
