"""``dusty draw``'s work: whose values to draw (a saved policy that belongs, or the exact solution), and the drawing."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dusty_cli.errors import DustyError, PolicyError, UsageError
from dusty_cli.learning.policy import (
    Policy,
    PolicyNotFound,
    load_policy,
)
from dusty_cli.model.apartment import Apartment
from dusty_cli.run.common import apartment_of
from dusty_cli.run.solving import solve

# ----------------------------------------------------------------------------
# draw

DRAWING_FORMATS = ("svg", "dot", "png")
"""What ``draw`` writes, chosen by the output file's suffix."""


@dataclass(frozen=True)
class DrawReport:
    """A drawing of an apartment shaded and arrowed by one policy's values, and where it went."""

    apartment: Apartment
    policy: Policy
    values: str
    """'saved policy' or 'exact solution': whose values were drawn."""
    policy_path: str | None
    """The saved policy drawn, or None for the exact solution."""
    why_exact: str | None
    """Why the exact solution was drawn: it was asked for, or no saved policy belongs to the apartment."""
    stale: bool
    """The saved policy's apartment file has changed since training."""
    format: str
    out: str | None
    """The file written, or None when the drawing is in ``text`` (SVG for stdout)."""
    text: str | None


class PolicyOfAnotherApartment(UsageError):
    """The policy asked for was trained on another apartment (or on other rooms)."""

    def __init__(self, path: str, policy: Policy, apartment: Apartment, rooms_differ: bool) -> None:
        what = "its rooms are not the apartment's rooms" if rooms_differ else "it was trained on another apartment"
        super().__init__(f"{path}: {what}")
        self.path, self.policy, self.apartment, self.rooms_differ = path, policy, apartment, rooms_differ


def belongs(policy: Policy, apartment: Apartment) -> bool:
    """The policy was trained on this apartment: the same file contents (digest), or the same file (its
    recorded absolute path; a version 1 policy's path as typed, from the current directory)."""
    if policy.digest and policy.digest == apartment.digest:
        return True
    recorded = policy.apartment_path or policy.source
    if not recorded:
        return False
    try:
        return Path(recorded).resolve() == Path(apartment.path or apartment.source).resolve()
    except (OSError, RuntimeError, ValueError):
        return False


def draw(
    apartment: Apartment | str | Path,
    *,
    out: str | Path | None,
    format: str = "svg",
    policy_path: str | Path | None = None,
    default_policy: str | Path | None = None,
    exact: bool = False,
) -> DrawReport:
    """Draw ``apartment`` with the values of a saved policy or of the exact solution, to ``out`` (None: text).

    ``policy_path`` must belong to the apartment (see ``belongs``); without it the policy at
    ``default_policy`` is drawn when it belongs, else the exact solution. ``exact`` draws the exact
    solution whatever is saved.
    """
    from dusty_cli.run.scene import build_scene

    apartment = apartment_of(apartment)
    if format not in DRAWING_FORMATS:
        raise ValueError(f"unknown drawing format {format!r}")
    if out is not None and apartment.source and Path(out).resolve() == Path(apartment.source).resolve():
        raise DustyError(f"{out}: is the apartment file itself; choose another name for the drawing")
    policy, path, why_exact, stale = None, None, "asked for", False
    if not exact and policy_path is not None:
        policy, path = load_policy(policy_path), str(policy_path)
        if not belongs(policy, apartment) or tuple(policy.rooms) != tuple(apartment.rooms):
            raise PolicyOfAnotherApartment(path, policy, apartment, belongs(policy, apartment))
    elif not exact and default_policy is not None:
        try:
            saved = load_policy(default_policy)
        except PolicyNotFound:
            why_exact = "no saved policy"
        except PolicyError:
            why_exact = "the saved policy cannot be read"
        else:
            if not belongs(saved, apartment):
                why_exact = f"the saved policy is of {saved.apartment}"
            elif tuple(saved.rooms) != tuple(apartment.rooms):
                why_exact = "the saved policy's rooms are not the file's rooms any more"
            else:
                policy, path = saved, str(default_policy)
    if policy is not None:  # it belongs: the same contents, or the same file changed since training (stale)
        stale, values, why_exact = policy.digest != apartment.digest, "saved policy", None
    else:
        policy, values = solve(apartment).policy, "exact solution"
    scene = build_scene(apartment, policy, f"the {values}" if path is None else f"the {values} {path}")
    content = _drawing(scene, format, Path(out).stem if out is not None else Path(apartment.source).stem)
    if out is None:
        return DrawReport(apartment, policy, values, path, why_exact, stale, format, None, content)
    from dusty_cli.reading.files import write_atomic

    if Path(out).is_dir():
        raise DustyError(f"{out}: is a directory; give the drawing a file name")
    folder = Path(out).parent
    if folder.exists() and not folder.is_dir():
        raise DustyError(f"{out}: cannot write the drawing ({folder} is a file, not a folder); choose another place")
    try:
        write_atomic(out, content)
    except OSError as error:
        raise DustyError(f"{out}: cannot write the drawing ({error.strerror}); choose another place") from None
    return DrawReport(apartment, policy, values, path, why_exact, stale, format, str(out), None)


def _drawing(scene, format: str, stem: str) -> str | bytes:
    if format == "dot":
        from dusty_cli.drawing.dot import scene_dot

        return scene_dot(scene, stem)
    from dusty_cli.drawing.svg import scene_svg

    svg = scene_svg(scene)
    if format == "svg":
        return svg
    from dusty_cli.drawing.png import render_png

    return render_png(svg)
