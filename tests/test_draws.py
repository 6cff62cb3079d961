"""The one stream of draws shared by training and the generators, and lazily spawned seeds."""

import numpy as np
import pytest

from dusty_cli.learning import draws
from dusty_cli.learning.draws import UNIT, Draws, pick
from dusty_cli.run import spawned


def test_a_pick_is_the_high_32_bits_scaled_and_a_number_the_high_53():
    raw = np.random.PCG64(42).random_raw(5000).tolist()
    stream = Draws(42)
    assert [stream(k) for k in range(1, 5001)] == [((x >> 32) * k) >> 32 for k, x in zip(range(1, 5001), raw)]
    ys = [x >> 11 for x in raw]
    assert [pick(y, 2**31 - 1) for y in ys] == [((x >> 32) * (2**31 - 1)) >> 32 for x in raw]
    assert [y * UNIT for y in ys] == [(x >> 11) * 2.0**-53 for x in raw]
    assert max(y * UNIT for y in ys) < 1.0


@pytest.mark.parametrize("chunk", [1, 3, 1000])
def test_the_chunk_size_never_changes_the_stream(monkeypatch, chunk):
    expected = [pick(x >> 11, 9) for x in np.random.PCG64(7).random_raw(3000).tolist()]
    monkeypatch.setattr(draws, "CHUNK", chunk)
    monkeypatch.setattr(draws, "FIRST_CHUNK", max(1, chunk // 2))
    stream = Draws(7)
    assert [stream(9) for _ in range(3000)] == expected
    listed = Draws(7)
    listed.ensure(2500)
    assert len(listed.buffer) - listed.pos >= 2500
    assert listed.buffer[:3000] == [x >> 11 for x in np.random.PCG64(7).random_raw(len(listed.buffer)).tolist()]


def test_spawned_seeds_are_spawn_s_children_made_one_at_a_time():
    children = np.random.SeedSequence(11).spawn(5)
    lazy = spawned(11, 5)
    for child, made in zip(children, lazy, strict=True):
        assert np.array_equal(child.generate_state(4), made.generate_state(4))
    # A count far beyond memory costs nothing until its streams are asked for.
    huge = spawned(11, 10**15)
    assert np.array_equal(next(huge).generate_state(4), children[0].generate_state(4))
