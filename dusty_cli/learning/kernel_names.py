"""The names of the training kernels, in one place: the command line's ``--kernel`` choices, the
trainer's check and the API's argument all read them here. Importing this costs nothing (no numpy).
"""

from __future__ import annotations

from enum import StrEnum
from typing import Literal, get_args


class KernelName(StrEnum):
    """Which training loop runs; the results are identical."""

    AUTO = "auto"
    """The compiled kernel when numba is installed and the run is long enough, else Python."""
    PYTHON = "python"
    COMPILED = "compiled"
    """The numba kernel (the ``fast`` extra)."""


KERNEL_NAMES = tuple(name.value for name in KernelName)
"""``('auto', 'python', 'compiled')``."""

Kernel = Literal["auto", "python", "compiled"]
"""The same names as a type, for the API's ``kernel`` argument (a name, never a loop: the loop is
``loop.learn``, run as Python or compiled)."""

assert get_args(Kernel) == KERNEL_NAMES, "the type and the enum list the same names"
