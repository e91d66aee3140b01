"""Per-run random streams: batch independence, seed determinism, distributions."""

import numpy as np
import pytest
from numba.np.random._constants import ziggurat_nor_r
from scipy import stats

from harness.run import pcg64
from harness.run.streams import Streams


def draw_sequence(streams):
    """A mixed sequence of draws, as an optimizer makes them."""
    return [
        streams.random(3, 4),
        streams.normal(5),
        streams.cauchy(2, 2),
        streams.integers(1, 181, 7),
        streams.permutation(6),
        streams.random(5000),  # crosses a block boundary
        streams.normal(1),
    ]


def test_seed_alone_equals_seed_in_batch():
    alone = draw_sequence(Streams([17]))
    batch = draw_sequence(Streams(range(100)))
    for a, b in zip(alone, batch):
        assert a.shape[0] == 1 and b.shape[0] == 100
        assert np.array_equal(a[0], b[17])


def test_block_size_does_not_change_the_numbers():
    small = draw_sequence(Streams([3, 4], block=7))
    large = draw_sequence(Streams([3, 4], block=100_000))
    for a, b in zip(small, large):
        assert np.array_equal(a, b)


def test_draws_are_the_generators_own_sequences():
    # Independent truth: numpy's PCG64 seeded with the same seed.
    s = Streams([5, 9])
    first, second = s.random(10), s.random(3, 2)
    normals = s.normal(4)
    for row, seed in enumerate([5, 9]):
        uniform_child, normal_child = np.random.SeedSequence(seed).spawn(2)
        expected = np.random.Generator(np.random.PCG64(uniform_child)).random(16)
        assert np.array_equal(np.concatenate([first[row], second[row].ravel()]), expected)
        expected = np.random.Generator(np.random.PCG64(normal_child)).standard_normal(4)
        assert np.array_equal(normals[row], expected)


def test_different_seeds_differ():
    x = Streams([1, 2]).random(10)
    assert not np.array_equal(x[0], x[1])


@pytest.mark.parametrize(
    "draw, cdf",
    [
        (lambda s: s.random(20_000), stats.uniform.cdf),
        (lambda s: s.normal(20_000), stats.norm.cdf),
        (lambda s: s.cauchy(20_000), stats.cauchy.cdf),
        (lambda s: s.uniform(-3.0, 5.0, 20_000), stats.uniform(loc=-3, scale=8).cdf),
    ],
)
def test_distributions_pass_kolmogorov_smirnov(draw, cdf):
    sample = draw(Streams([123]))[0]
    assert stats.kstest(sample, cdf).pvalue > 1e-3


def test_integers_cover_the_range_uniformly():
    x = Streams([0]).integers(1, 181, 180_000)[0]
    assert x.min() == 1 and x.max() == 180
    counts = np.bincount(x, minlength=181)[1:]
    assert stats.chisquare(counts).pvalue > 1e-3


def test_permutations_are_permutations():
    p = Streams(range(50)).permutation(9)
    assert np.array_equal(np.sort(p, axis=1), np.tile(np.arange(9), (50, 1)))


@pytest.mark.parametrize("kind", ["random", "standard_normal"])
def test_compiled_fills_are_the_generators_numbers_and_advance_its_state_exactly(kind):
    """Independent truth: NumPy's own Generator(PCG64) on the same seeds. Seven streams (four drawn side
    by side, three alone), blocks of uneven sizes written into column slices (as Streams refills), 1.2
    million numbers per stream, so the ziggurat's wedges and its tail beyond r = 3.654 are met many times;
    after each block the words are NumPy's state."""
    fill = {"random": pcg64.fill_uniforms, "standard_normal": pcg64.fill_normals}[kind]
    seeds = range(40, 47)
    numpys = [np.random.Generator(np.random.PCG64(seed)) for seed in seeds]
    states = np.array([pcg64.state_of(np.random.PCG64(seed)) for seed in seeds])
    out = np.empty((len(seeds), 300_001))
    drawn = []
    for width in (1, 4096, 3, 195_901, 300_001, 300_000, 100_000, 300_001):
        start = out.shape[1] - width
        fill(states, out[:, start:])
        expected = np.array([getattr(g, kind)(width) for g in numpys])
        assert np.array_equal(out[:, start:], expected)
        assert np.array_equal(states, [pcg64.state_of(g.bit_generator) for g in numpys])
        drawn.append(expected)
    if kind == "standard_normal":  # about 3 in 10,000 normals lie beyond the ziggurat's base layer
        assert (np.abs(np.concatenate(drawn, axis=1)) > ziggurat_nor_r).sum() > 1000
    else:
        assert np.concatenate(drawn, axis=1).min() < 1e-6


def test_the_state_words_are_the_bit_generators_and_refuse_another_kind():
    bit_generator = np.random.PCG64(11)
    state = bit_generator.state["state"]
    hi, lo, inc_hi, inc_lo = (int(w) for w in pcg64.state_of(bit_generator))
    assert ((hi << 64) | lo, (inc_hi << 64) | inc_lo) == (state["state"], state["inc"])
    with pytest.raises(TypeError, match="PCG64"):
        pcg64.state_of(np.random.MT19937(11))
