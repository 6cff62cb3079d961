"""The run layer: each command's work as one function that returns one frozen report.

Between the command line (which parses, calls one of these, renders the report
and maps errors to exit codes) and the library (loader, trainer, solver,
policy). Nothing here prints or exits, and nothing here formats text for
people: renderers read the reports. The Python API (``dusty_cli.api``) calls
the same functions, so a script gets exactly what a command computes.

Inputs are what a command line parses into: an apartment (a loaded
``Apartment`` or a path), the settings given as flags or keyword arguments
(``None`` means not given: the file's ``training`` section, then the default,
decides), and plain options.

One module per command's work (``training``, ``solving``, ``routing``, ...);
this package exports their names lazily, so that importing one of its modules
(``dusty_cli.run.generate``, say) imports nothing else of it: ``run.train``
imports the trainer when it is first used.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from dusty_cli.run.common import ProgressFactory, apartment_of, settings_for, spawned, spawned_child
    from dusty_cli.run.comparing import CompareReport, LearnerRuns, compare_learners
    from dusty_cli.run.limits import MAX_MATRIX_ROOMS, ROUTES_JSON_ROOMS, ROUTES_ROOMS
    from dusty_cli.run.new_file import InitReport, init
    from dusty_cli.run.picture import DRAWING_FORMATS, DrawReport, PolicyOfAnotherApartment, WhyExact, draw
    from dusty_cli.run.routing import RouteReport, route
    from dusty_cli.run.showing import ShowReport, show
    from dusty_cli.run.solving import SolveReport, solve
    from dusty_cli.run.sweeping import RunResult, references, sweep_run
    from dusty_cli.run.training import Advice, TrainReport, advice, farthest_dust, train
    from dusty_cli.run.training_seeds import SeedsReport, train_seeds

_HOMES = {
    "dusty_cli.run.common": ("ProgressFactory", "apartment_of", "settings_for", "spawned", "spawned_child"),
    "dusty_cli.run.comparing": ("CompareReport", "LearnerRuns", "compare_learners"),
    "dusty_cli.run.limits": ("MAX_MATRIX_ROOMS", "ROUTES_JSON_ROOMS", "ROUTES_ROOMS"),
    "dusty_cli.run.new_file": ("InitReport", "init"),
    "dusty_cli.run.picture": ("DRAWING_FORMATS", "DrawReport", "PolicyOfAnotherApartment", "WhyExact", "draw"),
    "dusty_cli.run.routing": ("RouteReport", "route"),
    "dusty_cli.run.showing": ("ShowReport", "show"),
    "dusty_cli.run.solving": ("SolveReport", "solve"),
    "dusty_cli.run.sweeping": ("RunResult", "references", "sweep_run"),
    "dusty_cli.run.training": ("Advice", "TrainReport", "advice", "farthest_dust", "train"),
    "dusty_cli.run.training_seeds": ("SeedsReport", "train_seeds"),
}
"""Where each exported name lives."""

_HOME_OF = {name: module for module, names in _HOMES.items() for name in names}

__all__ = [
    "DRAWING_FORMATS",
    "MAX_MATRIX_ROOMS",
    "ROUTES_JSON_ROOMS",
    "ROUTES_ROOMS",
    "Advice",
    "CompareReport",
    "DrawReport",
    "InitReport",
    "LearnerRuns",
    "PolicyOfAnotherApartment",
    "ProgressFactory",
    "RouteReport",
    "RunResult",
    "SeedsReport",
    "ShowReport",
    "SolveReport",
    "TrainReport",
    "WhyExact",
    "advice",
    "apartment_of",
    "compare_learners",
    "draw",
    "farthest_dust",
    "init",
    "references",
    "route",
    "settings_for",
    "show",
    "solve",
    "spawned",
    "spawned_child",
    "sweep_run",
    "train",
    "train_seeds",
]


def __getattr__(name: str) -> Any:
    """Import the module of ``name`` when it is first asked for (``run.train``, ``from dusty_cli.run import show``)."""
    home = _HOME_OF.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
