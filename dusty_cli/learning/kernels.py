"""The kernels' names, defined once: the word *kernel* means which implementation runs the loop.

Light on purpose (no numpy): the command line and the API import these names at start-up.
"""

from __future__ import annotations

from typing import Literal, get_args

Kernel = Literal["auto", "python", "compiled"]
"""``python`` runs ``loop.learn`` on lists, ``compiled`` the same function compiled by numba (the fast
extra), ``auto`` the compiled one only where it pays; all give identical results."""

KERNELS: tuple[Kernel, ...] = get_args(Kernel)
"""The kernel names, in the order the help lists them."""
