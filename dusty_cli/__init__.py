"""dusty: calibrate the Dusty3000 vacuum robot with tabular Q-learning.

The Python API (``dusty_cli.api``) is exported here, loaded on first use: the command
line imports this package too, and its start-up must not pay for numpy and yaml.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from dusty_cli.api import ByName, Result, TrainResult, TrainSettings, load, load_policy, solve, train
    from dusty_cli.errors import ApartmentError, DustyError, PolicyError, SettingsError, UnknownRoom, UsageError
    from dusty_cli.learning.solver import Convergence
    from dusty_cli.model.apartment import Apartment
    from dusty_cli.model.settings import Settings

_EXPORTS = {
    "load": "dusty_cli.api",
    "train": "dusty_cli.api",
    "solve": "dusty_cli.api",
    "load_policy": "dusty_cli.api",
    "Result": "dusty_cli.api",
    "TrainResult": "dusty_cli.api",
    "Convergence": "dusty_cli.learning.solver",
    "TrainSettings": "dusty_cli.api",
    "ByName": "dusty_cli.api",
    "Apartment": "dusty_cli.model.apartment",
    "Settings": "dusty_cli.model.settings",
    "DustyError": "dusty_cli.errors",
    "ApartmentError": "dusty_cli.errors",
    "PolicyError": "dusty_cli.errors",
    "SettingsError": "dusty_cli.errors",
    "UsageError": "dusty_cli.errors",
    "UnknownRoom": "dusty_cli.errors",
}

__all__ = [
    "Apartment",
    "ApartmentError",
    "ByName",
    "Convergence",
    "DustyError",
    "PolicyError",
    "Result",
    "Settings",
    "SettingsError",
    "TrainResult",
    "TrainSettings",
    "UnknownRoom",
    "UsageError",
    "__version__",
    "load",
    "load_policy",
    "solve",
    "train",
]


def __getattr__(name: str) -> Any:
    """Import an exported name's module the first time the name is asked for."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'dusty_cli' has no attribute '{name}'")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
