"""The optional compiled kernel (``pip install 'dusty[fast]'``): ``loop.learn`` compiled by numba.

There is no second copy of the loop: numba compiles the very function the
Python kernel runs (and the helpers it calls), so both give bit-identical
tables and step counts. Importing this module imports numba; the trainer only
does so when numba is installed and the job is big enough.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

from numba import njit
from numba.extending import overload

from dusty_cli.learning import loop, solver


def _inlined(helper: Callable[..., Any]) -> None:
    """Compile ``helper`` for the loop, inlined where the loop calls it (numba's IR inlining).

    Without it numba calls ``choose`` as a function at every greedy move, and its tuple return and
    arguments cost more than its work. The helpers allocate nothing, so they need none of numba's
    reference counting (``_nrt=False``): counting the arrays handed to ``choose`` at every move made the
    loop about five times slower.
    """

    def implementation(*args: Any) -> Callable[..., Any]:
        return helper

    # _nrt is numba's own switch for its reference counting, which its type hints leave out.
    overload(helper, inline="always", jit_options={"_nrt": False}, strict=False)(  # type: ignore[typeddict-unknown-key]
        implementation
    )


for _helper in (loop.pick, loop.choose, loop.room_max, loop.first_argmax):
    _inlined(_helper)


@functools.cache
def compiled(learner: int, slippery: bool) -> loop.Learn:
    """``loop.loop_for(learner, slippery)`` as machine code, for arrays: int32 rooms and moves, float64
    values, int64 draws. Each pair compiles (or loads from numba's cache) on its first call."""
    function: loop.Learn = njit(cache=True, nogil=True, _nrt=False)(loop.loop_for(learner, slippery))  # type: ignore[call-overload]  # _nrt: as above
    return function


def learn(graph: loop.Graph, table: loop.Table, stream: loop.Ints, state: loop.Ints, plan: loop.Plan) -> int:
    """``loop.learn`` compiled: the plan's learner on the graph's floor (``compiled``)."""
    return compiled(plan[4], len(graph[3]) > 0)(graph, table, stream, state, plan)


sweep_padded = njit(cache=True, nogil=True)(solver.sweep_padded)
"""One sweep of the exact solver's padded layout (``solver.sweep_padded``) as machine code."""
