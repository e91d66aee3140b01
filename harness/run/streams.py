"""Per-run random streams that do not depend on what else is in the batch.

Each run owns two PCG64 streams spawned from its seed's ``SeedSequence``: one of uniform doubles and
one of standard normals, exactly the numbers ``numpy.random.Generator(PCG64(child))`` gives with
``random`` and ``standard_normal`` (produced by compiled code: :mod:`harness.run.pcg64`). A draw of
shape ``s`` for a batch of R runs takes the next ``prod(s)`` values of every run's stream and returns
them as ``(R, *s)``. Because every run of a batch takes the same number of values per call, seed 17
sees the same numbers alone or in a batch of 100, bit for bit.

Values are produced a block at a time, written in place into one ``(R, block)`` buffer (one compiled
call for all runs per block, the runs' generator states kept as words between blocks), and the other
distributions are exact transforms of the uniforms, vectorised over the whole batch: Cauchy by
``tan(pi (u - 1/2))``, integers by ``floor``, permutations by ``argsort``. So no draw loops over runs in
Python.
"""

from __future__ import annotations

import math

import numpy as np

from harness.run import pcg64


class _Stream:
    """One buffered stream per run: ``take(n)`` is the next n values of every run, ``(R, n)``.

    ``states`` (R, 4) are the runs' PCG64 words (:func:`harness.run.pcg64.state_of`), advanced by
    ``fill(states, out)`` as it writes the next numbers of every run into the rows of ``out``.
    """

    def __init__(self, states: np.ndarray, fill, block: int):
        self._states = states
        self._fill = fill
        self._buffer = np.empty((len(states), block))
        self._pos = block

    def take(self, n: int) -> np.ndarray:
        width = self._buffer.shape[1]
        if self._pos + n > width:
            rest = width - self._pos
            fresh = np.empty((len(self._states), max(width, n + rest)))
            fresh[:, :rest] = self._buffer[:, self._pos :]
            self._fill(self._states, fresh[:, rest:])
            self._buffer, self._pos = fresh, 0
        out = self._buffer[:, self._pos : self._pos + n]
        self._pos += n
        return out


class Streams:
    """Random draws with a leading runs axis, independent streams per seed."""

    def __init__(self, seeds, block: int = 4096):
        self.seeds = tuple(int(s) for s in seeds)
        words = np.array([[pcg64.state_of(np.random.PCG64(child)) for child in np.random.SeedSequence(s).spawn(2)]
                          for s in self.seeds], dtype=np.uint64).reshape(-1, 2, 4)  # (R, stream, word)
        self._uniforms = _Stream(words[:, 0].copy(), pcg64.fill_uniforms, block)
        self._normals = _Stream(words[:, 1].copy(), pcg64.fill_normals, block)

    @property
    def n_runs(self) -> int:
        return len(self.seeds)

    def _uniform(self, shape: tuple[int, ...]) -> np.ndarray:
        return self._uniforms.take(math.prod(shape)).reshape((self.n_runs, *shape))

    def random(self, *shape: int) -> np.ndarray:
        """U[0, 1) of shape ``(R, *shape)``."""
        return self._uniform(shape)

    def uniform(self, low, high, *shape: int) -> np.ndarray:
        """U[low, high) of shape ``(R, *shape)``; low/high broadcast against it."""
        return low + (high - low) * self._uniform(shape)

    def normal(self, *shape: int) -> np.ndarray:
        """Standard normal N(0, 1) of shape ``(R, *shape)``."""
        return self._normals.take(math.prod(shape)).reshape((self.n_runs, *shape))

    def cauchy(self, *shape: int) -> np.ndarray:
        """Standard Cauchy of shape ``(R, *shape)``: tan(pi (u - 1/2))."""
        return np.tan(np.pi * (self._uniform(shape) - 0.5))

    def integers(self, low: int, high: int, *shape: int) -> np.ndarray:
        """Integers uniform on ``low, ..., high - 1`` of shape ``(R, *shape)``."""
        scaled = self._uniform(shape) * (high - low)
        values = np.floor(scaled, out=scaled).astype(np.int64)
        if low:
            values += low
        return values

    def permutation(self, n: int) -> np.ndarray:
        """A uniformly random permutation of ``0 .. n-1`` per run: ``(R, n)``."""
        return np.argsort(self._uniform((n,)), axis=1, kind="stable")
