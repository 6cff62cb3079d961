"""``dusty draw``: an apartment drawn with one policy's values, as SVG, DOT or PNG."""

from pathlib import Path
from typing import Annotated

import typer

from dusty_cli.cli.options import DEFAULT_POLICY, ApartmentArg, command, missing_policy_hint
from dusty_cli.cli.output import console
from dusty_cli.errors import DustyError, UsageError


def drawing_out(out: str | None, apartment: Path) -> tuple[Path | None, str]:
    """Where the drawing goes (None: stdout) and its format, from --out's suffix."""
    if out == "-":
        return None, "svg"
    if out is None:
        stem = apartment.name[: -len(".yaml")] if apartment.name.endswith(".yaml") else apartment.stem
        return Path(f"{stem or 'drawing'}.svg"), "svg"
    if not out.strip():
        raise UsageError("--out is empty; give a file name ending in .svg, .dot or .png, or - for SVG on stdout")
    suffix = Path(out).suffix.lower()
    if suffix not in (".svg", ".dot", ".png"):
        shown = f"'{suffix}'" if suffix else "no suffix"
        raise UsageError(
            f"--out {out}: {shown} is not a drawing format dusty writes; end the name with .svg, .dot or .png "
            "(or give - for SVG on stdout)"
        )
    return Path(out), suffix[1:]


def draw_command(
    apartment: ApartmentArg,
    out: Annotated[
        str | None,
        typer.Option(
            "--out",
            metavar="FILE",
            show_default="STEM.svg, STEM being APARTMENT's name without .yaml",
            help="The drawing: .svg, .dot (Graphviz) or .png (needs the png extra); - writes SVG to stdout.",
        ),
    ] = None,
    policy_path: Annotated[
        Path | None,
        typer.Option(
            "--policy",
            metavar="PATH",
            show_default=False,
            help=f"Draw this saved policy (it must be of APARTMENT). Default: {DEFAULT_POLICY} when it is.",
        ),
    ] = None,
    exact: Annotated[
        bool, typer.Option("--exact", help="Draw the exact solution's values (see 'dusty solve').")
    ] = False,
) -> None:
    """Draw APARTMENT: rooms shaded by their best value, doors, and the best move from each room as an arrow.

    The values come from the saved policy when it belongs to APARTMENT, else from the exact solution;
    a line on stderr says which. A grid plan (positions on whole-number cells, doors between
    neighbours) is drawn as a floor-plan heat map.
    """
    from dusty_cli.learning.policy import PolicyNotFound
    from dusty_cli.run import picture
    from dusty_cli.text import lines

    if exact and policy_path is not None:
        raise UsageError("give either --policy PATH or --exact, not both")
    target, fmt = drawing_out(out, apartment)
    if fmt == "png":
        from dusty_cli.drawing.png import require

        require()
    try:
        report = picture.draw(
            apartment, out=target, format=fmt, policy_path=policy_path, default_policy=DEFAULT_POLICY, exact=exact
        )
    except PolicyNotFound:
        raise DustyError(missing_policy_hint(policy_path or DEFAULT_POLICY)) from None
    except picture.PolicyOfAnotherApartment as error:
        source = error.apartment.source
        if error.rooms_differ:
            why = f"its rooms are not the rooms of {source} any more"
        else:
            why = f"it is the policy of {error.policy.apartment} ({error.policy.source}), not of {source}"
        train = f"dusty train {source}" + ("" if Path(error.path) == DEFAULT_POLICY else f" --out {error.path}")
        raise UsageError(
            f"{error.path}: {why}; train it with '{train}', or draw the exact values with --exact"
        ) from None
    err = console(stderr=True)
    lines.print_warnings(err, report.apartment)
    if report.stale:
        source = report.policy.source
        lines.warn(err, f"the policy is stale: {source} changed since training; retrain with 'dusty train {source}'")
    where = "stdout" if report.out is None else report.out
    if report.policy_path is not None:
        origin = f"the saved policy {report.policy_path}"
    else:
        origin = "the exact solution" + (f" ({report.why_exact})" if report.why_exact != "asked for" else "")
    err.print(
        f"dusty draw: drew {report.apartment.source} with the values of {origin} to {where}",
        markup=False,
        soft_wrap=True,
    )
    if report.text is not None:
        typer.echo(report.text, nl=False)


def register(app: typer.Typer) -> None:
    command(
        app,
        "draw",
        "dusty draw apartments/seven_rooms.yaml",
        "dusty draw apartments/seven_rooms.yaml --exact --out seven.png",
        "dusty draw grid.yaml --policy runs/grid.json --out grid.dot",
    )(draw_command)
