"""The errors dusty reports to its users.

Every error carries a complete, one-line message: the file, the place, what is
wrong and what to do. The command line prints it and exits with ``exit_code``.
"""

from __future__ import annotations


class DustyError(Exception):
    """A problem the user can fix; its message is shown as is."""

    exit_code = 1


class ApartmentError(DustyError):
    """An apartment file cannot be read or does not describe a valid apartment."""


class PolicyError(DustyError):
    """A saved policy file is missing, damaged or not a dusty policy."""


class UsageError(DustyError):
    """The command line (or an API call) asks for something that cannot be done (exit code 2)."""

    exit_code = 2


class SettingsError(UsageError):
    """A training setting is out of range, of the wrong type, or does not fit with the others.

    ``settings`` names the settings involved, the one to change first, so that a caller can point
    at where it was written. Raised for flags and keyword arguments; the loader and the policy
    reader turn it into their own errors, with the file's place.
    """

    def __init__(self, message: str, settings: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.settings = settings


class RoomKeyError(UsageError, KeyError):
    """A lookup by room name found nothing: a ``KeyError`` too, so that mappings by room name raise it."""

    def __str__(self) -> str:  # the message, not KeyError's quoted repr of it
        return str(self.args[0])


class UnknownRoom(RoomKeyError):
    """A room name matches no room; ``name`` is the name as given, ``hint`` names the closest room and the rooms."""

    def __init__(self, name: str, hint: str) -> None:
        super().__init__(f"unknown room '{name}'; {hint}")
        self.name, self.hint = name, hint


class NoBestMove(RoomKeyError):
    """``Result.next`` of a room without a best next room (``Result.stuck`` lists them)."""


class NoDoor(RoomKeyError):
    """``Result.q[room][other]`` where no door leads from ``room`` into ``other``."""


class ArgumentTypeError(UsageError, TypeError):
    """An API call got an argument of the wrong type; the message names the parameter and the type it takes."""
