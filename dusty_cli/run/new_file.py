"""``dusty init``'s work: write the commented template, never over a file."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dusty_cli.errors import DustyError
from dusty_cli.model.apartment import Apartment, load_apartment


@dataclass(frozen=True)
class InitReport:
    """The apartment file ``init`` wrote, checked by the loader like any other."""

    path: str
    apartment: Apartment


def init(path: str | Path) -> InitReport:
    """Write the commented template to ``path``, which must not exist yet."""
    from dusty_cli.model.template import template
    from dusty_cli.reading.files import cannot_write, write_new
    from dusty_cli.reading.outputs import Output, check_outputs

    where = str(path)
    target = Path(path)
    check_outputs([Output(where, "the file", "PATH", then="check the path")])
    if target.exists() or target.is_symlink():
        raise DustyError(f"{where}: already exists; dusty init never overwrites a file, so choose another path")
    try:
        write_new(target, template(target))
    except FileExistsError:
        raise DustyError(
            f"{where}: already exists; dusty init never overwrites a file, so choose another path"
        ) from None
    except OSError as error:
        raise DustyError(cannot_write(where, "the file", error, "check the path")) from None
    return InitReport(where, load_apartment(target))
