"""``dusty draw``: an apartment drawn with one policy's values, as SVG, DOT or PNG."""

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from dusty_cli.cli.options import DEFAULT_POLICY, ApartmentArg, CleanOpt, clean_rule, command, missing_policy_hint
from dusty_cli.cli.output import console
from dusty_cli.errors import DustyError, UsageError
from dusty_cli.names import printable
from dusty_cli.reading.outputs import Output, check_name, check_outputs, write_outputs

if TYPE_CHECKING:
    from dusty_cli.run.scene import Scene


def drawing_out(out: str | None, apartment: Path) -> tuple[Path | None, str]:
    """Where the drawing goes (None: stdout) and its format, from --out's suffix."""
    if out == "-":
        return None, "svg"
    if out is None:
        stem = apartment.name[: -len(".yaml")] if apartment.name.endswith(".yaml") else apartment.stem
        return Path(f"{stem or 'drawing'}.svg"), "svg"
    if not out.strip():
        raise UsageError("--out is empty; give a file name ending in .svg, .dot or .png, or - for SVG on stdout")
    check_name(out, "--out")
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
            show_default="STEM.svg, STEM being APARTMENT's name without .yaml",
            help="The drawing: .svg, .dot (Graphviz) or .png (needs the png extra); - writes SVG to stdout.",
        ),
    ] = None,
    policy_path: Annotated[
        Path | None,
        typer.Option(
            "--policy",
            show_default=False,
            help=f"Draw this saved policy (it must be of APARTMENT). Default: {DEFAULT_POLICY} when it is.",
        ),
    ] = None,
    exact: Annotated[
        bool, typer.Option("--exact", help="Draw the exact solution's values (see 'dusty solve').")
    ] = False,
    clean: CleanOpt = None,
    tour_from: Annotated[
        str | None,
        typer.Option(
            "--tour-from",
            show_default=False,
            help="With clean: all, draw the tour from ROOM, its moves numbered in order, instead of every best move.",
        ),
    ] = None,
) -> None:
    """Draw APARTMENT: rooms shaded by their best value, doors, and the best move from each room as an arrow.

    The values come from the saved policy when it belongs to APARTMENT, else from the exact solution;
    a line on stderr says which. A grid plan (positions on whole-number cells, doors between
    neighbours) is drawn as a floor-plan heat map.
    """
    from dusty_cli.learning.policy_file import PolicyNotFound
    from dusty_cli.run import picture
    from dusty_cli.run.common import apartment_of
    from dusty_cli.text import lines, messages

    if exact and policy_path is not None:
        raise UsageError("give either --policy PATH or --exact, not both")
    target, fmt = drawing_out(out, apartment)
    if fmt == "png":
        from dusty_cli.drawing.png import require

        require()
    output = Output(target, "the drawing", "--out") if target is not None else None
    check_outputs([output], [(apartment, "apartment"), (policy_path or DEFAULT_POLICY, "policy")])
    checked = apartment_of(apartment)
    try:
        report = picture.draw(
            checked,
            policy_path=policy_path,
            default_policy=DEFAULT_POLICY,
            exact=exact,
            clean=clean_rule(clean),
            tour_from=tour_from,
        )
    except PolicyNotFound:
        raise DustyError(missing_policy_hint(policy_path or DEFAULT_POLICY)) from None
    except picture.PolicyOfAnotherApartment as error:
        raise UsageError(messages.another_apartment_text(error, Path(error.path) == DEFAULT_POLICY)) from None
    stem = target.stem if target is not None else Path(checked.source).stem
    content = drawing(report.scene, fmt, stem)
    if output is not None:
        write_outputs([(output, content)])
    err = console(stderr=True)
    lines.print_warnings(err, report.apartment)
    if report.stale:
        lines.warn(err, messages.stale_text(report.policy))
    drew = messages.drew_text(report, "stdout" if target is None else str(target))
    err.print(printable(drew), markup=False, soft_wrap=True)
    if target is None:
        assert isinstance(content, str)  # SVG
        typer.echo(content, nl=False)


def drawing(scene: "Scene", fmt: str, stem: str) -> str | bytes:
    """The scene as ``fmt`` (svg, dot or png): the drawing package renders it."""
    if fmt == "dot":
        from dusty_cli.drawing.dot import scene_dot

        return scene_dot(scene, stem)
    from dusty_cli.drawing.svg import scene_svg

    svg = scene_svg(scene)
    if fmt == "svg":
        return svg
    from dusty_cli.drawing.png import render_png

    return render_png(svg)


def register(app: typer.Typer) -> None:
    command(
        app,
        "draw",
        "dusty draw apartments/seven_rooms.yaml",
        "dusty draw apartments/seven_rooms.yaml --exact --out seven.png",
        "dusty draw grid.yaml --policy runs/grid.json --out grid.dot",
        "dusty draw flat.yaml --clean all --tour-from kitchen --out tour.png",
    )(draw_command)
