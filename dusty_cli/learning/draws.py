"""Random draws: a seed's raw PCG64 stream, shared by training and the generators.

Every draw starts as one raw 64-bit output ``x`` of numpy's PCG64 bit generator
(numpy keeps that raw stream stable across versions; ``Generator`` methods are
not used). The stream holds ``y = x >> 11``, its high 53 bits, which fit a
signed 64-bit integer, so the same arithmetic runs in plain Python and in numba
without unsigned types:

- a pick among ``k`` choices is ``((y >> 21) * k) >> 32``: the high 32 bits of
  ``x`` scaled to ``[0, k)`` (``pick``);
- a uniform number in [0, 1) is ``y * UNIT`` (``UNIT`` = 2**-53).

Draws are fetched in chunks and consumed in a fixed order, so the chunk size
never changes a result. numpy is imported only when a stream is made.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any

from dusty_cli.learning.loop import UNIT, pick  # they live with the loop, so that numba's cache sees their changes

if TYPE_CHECKING:
    import numpy
    import numpy as np
    from numpy.typing import NDArray

__all__ = ["ARRAY_CHUNK", "CHUNK", "FIRST_CHUNK", "UNIT", "Draws", "pick", "seed_sequence"]

CHUNK = 1 << 13
"""Raw draws fetched from the bit generator at a time for the list stream, at most: 64 KiB, small enough
for the allocator to reuse memory instead of mapping fresh pages for every chunk."""
FIRST_CHUNK = 1 << 12
"""The first fetch is this small (a short run needs few draws); each next one doubles, up to the chunk."""
LEAD = 8
"""Free slots before each chunk of the array stream, for the draws the loop left unread in the one before
(fewer than ``loop.MOST_DRAWS``): the chunk is made after them instead of being copied behind them."""
ARRAY_CHUNK = 1 << 16
"""The most draws fetched at a time for the compiled kernel's array stream (512 KiB): each fetch costs a
call of the compiled loop, so its chunks are larger; memory still never depends on the run's length."""


@functools.lru_cache(maxsize=64)
def seed_sequence(seed: int) -> np.random.SeedSequence:
    """numpy's ``SeedSequence(seed)``, made once per seed: ``PCG64(seed)`` makes the same one each time, and
    making it is a tenth of a short compiled run's fixed cost. (Only read: ``PCG64`` never spawns from it.)"""
    import numpy as np

    return np.random.SeedSequence(seed)


class Draws:
    """A seed's stream of draws ``y``, fetched in chunks.

    Generators call it for one pick at a time; the training loop reads ``buffer``
    from ``pos`` (a list for the Python kernel, an int64 array for the compiled one)
    after ``ensure`` or ``array`` made enough draws available, and moves ``pos`` on.
    """

    def __init__(self, seed: int | np.random.SeedSequence | None) -> None:
        import numpy as np

        self._np = np
        self._shift = np.uint64(11)
        self._bits = np.random.PCG64(seed_sequence(seed) if isinstance(seed, int) else seed)
        self._next = min(FIRST_CHUNK, CHUNK)
        self._ahead: Any = None  # with ``prefetch``: the thread making the next chunk, and its future
        self.buffer: list[int] | NDArray[np.int64] = []
        self.pos = 0

    def _fetch(self, size: int) -> NDArray[np.int64]:
        raw = self._bits.random_raw(size)
        self._np.right_shift(raw, self._shift, out=raw)  # in place: y < 2**53 reads the same as int64
        return raw.view(self._np.int64)

    def _block(self, size: int) -> NDArray[np.int64]:
        """``size`` fresh draws for the array stream, after ``LEAD`` free slots (see ``_joined``)."""
        np = self._np
        block: NDArray[numpy.int64] = np.empty(LEAD + size, dtype=np.int64)
        np.right_shift(self._bits.random_raw(size), self._shift, out=block[LEAD:].view(np.uint64))
        return block

    def _joined(self, buffer: NDArray[np.int64], block: NDArray[np.int64]) -> NDArray[np.int64]:
        """The unread rest of ``buffer`` followed by ``block``'s draws, read from its start (``pos`` becomes 0):
        the rest (the loop leaves fewer than ``MOST_DRAWS``) goes into the block's free slots, so the chunk
        itself is never copied."""
        rest = buffer[self.pos :]
        self.pos = 0
        if len(rest) > LEAD:
            return self._np.concatenate([rest, block[LEAD:]])
        start = LEAD - len(rest)
        block[start:LEAD] = rest
        return block[start:]

    def __call__(self, k: int) -> int:
        """One of ``k`` choices, ``0 <= draw < k``."""
        self.ensure(1)
        y = int(self.buffer[self.pos])
        self.pos += 1
        return pick(y, k)

    def ensure(self, needed: int) -> None:
        """Make at least ``needed`` unread draws available in ``buffer`` (a list) from ``pos``."""
        if len(self.buffer) - self.pos >= needed:
            return
        rest = list(self.buffer[self.pos :])
        size = max(self._next, needed)
        self._next = min(2 * self._next, CHUNK)
        self.buffer = rest + self._fetch(size).tolist()
        self.pos = 0

    def prefetch(self) -> None:
        """From now on, make each next ``ARRAY_CHUNK`` of the array stream on a thread while the compiled loop
        reads the one before (numpy's generator and the loop both run without the GIL): on a second core the
        draws cost the loop nothing. The stream is the same; ``close`` stops the thread."""
        if self._ahead is None:
            from concurrent.futures import ThreadPoolExecutor

            maker = ThreadPoolExecutor(1, thread_name_prefix="dusty-draws")
            self._ahead = (maker, maker.submit(self._block, ARRAY_CHUNK))

    def close(self) -> None:
        """Stop the ``prefetch`` thread, if there is one."""
        if self._ahead is not None:
            maker, _ = self._ahead
            self._ahead = None
            maker.shutdown(wait=True, cancel_futures=True)

    def array(self, needed: int, wanted: int = 0) -> NDArray[np.int64]:
        """Like ``ensure``, for the compiled kernel: ``buffer`` becomes an int64 array. When it must fetch,
        it fetches about ``wanted`` draws (at most ``ARRAY_CHUNK``); without a wish, the doubling chunks;
        after ``prefetch``, the chunk the thread made."""
        np = self._np
        buffer: NDArray[numpy.int64] = (
            self.buffer if isinstance(self.buffer, np.ndarray) else np.asarray(self.buffer, dtype=np.int64)
        )
        if len(buffer) - self.pos < needed and self._ahead is not None:
            maker, future = self._ahead
            block = future.result()
            self._ahead = (maker, maker.submit(self._block, ARRAY_CHUNK))
            buffer = self._joined(buffer, block)
        elif len(buffer) - self.pos < needed:
            if wanted:
                size = max(needed, min(wanted, ARRAY_CHUNK))
            else:
                size = max(self._next, needed)
                self._next = min(2 * self._next, ARRAY_CHUNK)
            buffer = self._joined(buffer, self._block(size))
        self.buffer = buffer
        return buffer
