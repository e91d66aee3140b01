"""Progress on stderr: a bar per experiment, and an overall line above them for a job of several parts.

:func:`progress_bar` is the bar :func:`harness.run.execute.drive` updates as runs are committed.
:class:`Overall` is the line ``beetlebench reproduce`` shows above the parts' bars: parts done, runs
done and an estimate of the time left. The estimate needs what each part is expected to cost before
it starts; the committed canonical data hold each run's wall time, so a part's expected seconds are
its runs still to do times the mean wall time of its committed runs, over the workers
(:func:`expected_seconds`). This machine is not that one, so the estimate scales the remaining
expected seconds by the ratio of the time elapsed to the expected seconds of the runs done so far
(:func:`time_left`); with a part that has no canonical data the time left is shown as unknown.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def progress_bar(total: int, name: str, enabled):
    """A tqdm bar of ``total`` runs named ``name``; ``enabled`` is a bool, or an :class:`Overall` whose
    current part this bar is (it updates the overall line too)."""
    if isinstance(enabled, Overall):
        return enabled.part(total, name)
    if not enabled or total == 0:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=name, unit="run", file=sys.stderr, dynamic_ncols=True, smoothing=0.05)


@dataclasses.dataclass(frozen=True)
class Part:
    name: str
    runs: int  # runs still to do
    expected_s: float | None  # their expected wall time on the committed data's machine; None: unknown


def expected_seconds(runs: int, mean_wall_s: float | None, workers: int) -> float | None:
    """What ``runs`` runs are expected to cost on ``workers`` workers at ``mean_wall_s`` each (None: unknown)."""
    if mean_wall_s is None or not math.isfinite(mean_wall_s):
        return None
    return runs * mean_wall_s / max(workers, 1)


def time_left(parts: list[Part], done: list[int], elapsed_s: float) -> float | None:
    """Seconds left, when ``done[i]`` runs of part i are done after ``elapsed_s`` seconds: the expected
    seconds of what is left, scaled by elapsed / expected seconds of what is done. None while nothing
    is done, or while a part with runs left has no expectation."""
    if any(p.expected_s is None and d < p.runs for p, d in zip(parts, done)):
        return None
    known = [(p, d) for p, d in zip(parts, done) if p.runs and p.expected_s is not None]
    expected_done = sum(p.expected_s * d / p.runs for p, d in known)
    if expected_done <= 0:
        return None
    return elapsed_s / expected_done * sum(p.expected_s * (p.runs - d) / p.runs for p, d in known)


class Overall:
    """The overall line: ``reproduce: part 2/3 paper-table3 · 12,000/21,328 runs · 3:10 elapsed · about 6:40 left``."""

    def __init__(self, parts: list[Part], label: str = "reproduce", clock=time.perf_counter):
        from tqdm import tqdm

        self.parts, self.done, self.clock = parts, [0] * len(parts), clock
        self.index, self.start = -1, clock()
        self.bar = tqdm(total=sum(p.runs for p in parts), desc=label, unit="run", file=sys.stderr,
                        dynamic_ncols=True, position=0, bar_format="{desc}: {n_fmt}/{total_fmt} runs{postfix}")
        self._show()

    def part(self, total: int, name: str):
        """The bar of the next part (named ``name``, ``total`` runs to do), which also moves this line."""
        self.index += 1  # the parts run in their order, each through one bar
        self._show()
        return _PartBar(self, progress_bar(total, name, True))

    def update(self, n: int) -> None:
        if 0 <= self.index < len(self.parts):
            self.done[self.index] += n
        self.bar.update(n)
        self._show()

    def line(self) -> str:
        elapsed = self.clock() - self.start
        left = time_left(self.parts, self.done, elapsed)
        where = f"part {self.index + 1}/{len(self.parts)} {self.parts[self.index].name}" if self.index >= 0 else "starting"
        return f"{where} · {_clock(elapsed)} elapsed · " + ("time left unknown yet" if left is None
                                                           else f"about {_clock(left)} left")

    def _show(self) -> None:
        self.bar.set_postfix_str(self.line(), refresh=True)

    def close(self) -> None:
        self.bar.close()


class _PartBar:
    def __init__(self, overall: Overall, bar):
        self.overall, self.bar = overall, bar

    def update(self, n: int) -> None:
        self.bar.update(n)
        self.overall.update(n)

    def close(self) -> None:
        self.bar.close()


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 60}:{seconds % 60:02d}"
