"""Per-run random streams: batch independence, seed determinism, distributions."""

import numpy as np
import pytest
from scipy import stats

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


def test_compiled_normals_are_the_generators_numbers_and_leave_it_in_the_same_state():
    from harness.run.normals import fill

    for seed in range(5):
        ours, numpys = (np.random.Generator(np.random.PCG64(seed)) for _ in range(2))
        out, expected = np.empty(200_000), np.empty(200_000)
        fill(ours, out)  # 200,000 normals reach the ziggurat's rare tail path about 1,400 times
        numpys.standard_normal(out=expected)
        assert np.array_equal(out, expected)
        assert np.array_equal(ours.standard_normal(7), numpys.standard_normal(7))  # the same state after
