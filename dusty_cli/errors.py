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


class SettingsError(DustyError):
    """A training setting is out of range or of the wrong type."""


class UsageError(DustyError):
    """The command line asks for something that cannot be done (exit code 2)."""

    exit_code = 2
