"""The ``dusty`` script and ``python -m dusty_cli``: Ctrl-C while dusty starts is one line and exit 130."""

from __future__ import annotations

import sys


def main() -> None:
    """Import the command line (the slow part of starting) and run it."""
    try:
        from dusty_cli.cli import main as run_cli
    except KeyboardInterrupt:
        try:
            sys.stderr.write("dusty: interrupted\n")
        finally:
            raise SystemExit(130) from None
    run_cli()


if __name__ == "__main__":
    main()
