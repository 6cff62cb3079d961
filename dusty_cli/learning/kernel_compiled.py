"""The optional compiled kernel (``pip install 'dusty[fast]'``): ``loop.run`` compiled by numba.

There is no second copy of the loop: numba compiles the very function the
Python kernel runs (and the helpers it calls), so both give bit-identical
tables and step counts. Importing this module imports numba; the trainer only
does so when numba is installed and the job is big enough.
"""

from __future__ import annotations

from numba import njit
from numba.extending import register_jitable

from dusty_cli.learning import loop

# The helpers the loop calls, compiled for it. They allocate nothing, so they are compiled without
# numba's reference counting (``_nrt=False``): counting the arrays handed to ``choose`` at every move
# made the loop about five times slower.
for _helper in (loop.pick, loop.choose, loop.room_max, loop.first_argmax):
    register_jitable(_nrt=False)(_helper)

run = njit(cache=True, nogil=True)(loop.run)
"""``loop.run`` as machine code, for arrays: int32 rooms and moves, float64 values, int64 draws."""
