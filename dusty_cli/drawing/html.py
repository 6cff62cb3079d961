"""``dusty report``'s page: one self-contained HTML file (inline SVG, CSS and script, the run as JSON).

It never asks the network for anything: the style sheet and the script are package data
(``drawing/page/report.css`` and ``report.js``) written into the page, the drawing is
``drawing.svg.scene_svg`` of the same scene ``dusty draw`` draws, the learning curve is
``drawing.chart.curve_svg``. Words for people (the settings line, the verdict, each traced
update in the article's notation) come from the text layer as ``Words``, so that the page
and the terminal say the same thing. Same run, same bytes.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from html import escape
from importlib import resources
from typing import Any

import numpy as np

from dusty_cli.drawing.chart import curve_svg
from dusty_cli.drawing.svg import scene_svg
from dusty_cli.model.rewards import Rewards
from dusty_cli.run.report import FULL_ROOMS, PageReport
from dusty_cli.run.scene import Scene

MATRIX_ROOMS = 30
"""Up to this many rooms a table is a matrix (in column blocks); above, one row per room lists its doors."""
BLOCK_COLUMNS = 8
"""Columns per block of a matrix wider than this."""
PLAYER_MATRIX_ROOMS = 12
"""The episode player shows the whole table up to this many rooms, else the updated room's row."""


@dataclass(frozen=True)
class Words:
    """What the page says in words, written by the text layer (``text.trace.page_words``)."""

    settings: str
    verdict: str
    good: bool
    """Is the greedy route optimal from every room that can reach dust?"""
    steps: tuple[tuple[str, tuple[str, ...]], ...] = ()
    """Per traced step: its heading line and its update lines."""
    curve: str = "learning curve"


def asset(name: str) -> str:
    return resources.files("dusty_cli.drawing").joinpath("page", name).read_text(encoding="utf-8")


def page(report: PageReport, words: Words) -> str:
    """The whole page as text."""
    apartment = report.trained.apartment
    title = f"dusty report: {apartment.name}"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; "
        "script-src 'unsafe-inline'; img-src data:\">",
        f'<meta name="generator" content="dusty {escape(report.version)}">',
        f"<title>{escape(title)}</title>",
        f"<style>\n{asset('report.css')}</style>",
        "</head>",
        "<body>",
        header(report, words),
        "<main>",
        '<div class="stage">',
        drawing(report),
        "</div>",
        '<div class="panels">',
    ]
    if report.full:
        parts += [rollout_section(), episodes_section(report)]
    parts.append(curve_section(report, words))
    if report.full:
        parts += [exact_section(report), table_section(report)]
    else:
        parts.append(
            f'<section id="left-out"><h2>Left out</h2><p class="note">This apartment has '
            f"{apartment.rewards.n_rooms:,} rooms, more than {FULL_ROOMS:,}: the page keeps the drawing, the "
            "learning curve and the verdict, and leaves out the players and the tables (see "
            "<code>dusty train --json</code> for every value).</p></section>"
        )
    parts += [
        "</div>",
        "</main>",
        f"<footer>Made by dusty {escape(report.version)} with <code>{escape(report.command)}</code>. "
        "This page is self-contained: it asks no network for anything.</footer>",
        f'<script type="application/json" id="dusty-data">{page_json(report, words)}</script>',
        f"<script>\n{asset('report.js')}</script>",
        "</body>",
        "</html>",
    ]
    return "\n".join(parts) + "\n"


def header(report: PageReport, words: Words) -> str:
    run = report.trained
    apartment = run.apartment
    saved = f"saved to <code>{escape(run.saved_to)}</code>" if run.saved_to else "not saved (--no-save)"
    verdict = "good" if words.good else "bad"
    facts, _, settings = words.settings.partition(" | ")
    rows = [
        ("apartment", f"<code>{escape(apartment.source)}</code>: {escape(facts.split(': ', 1)[-1])}"),
        ("settings", escape(settings or facts)),
        ("run", f"seed {run.settings.seed} · dusty {escape(report.version)}"),
        ("reproduce", f'<code class="command">{escape(report.command)}</code>'),
        ("policy", saved),
        ("verdict", f'<span class="verdict {verdict}" id="verdict">{escape(words.verdict)}</span>'),
    ]
    facts = "\n".join(f"<dt>{name}</dt><dd>{value}</dd>" for name, value in rows)
    return (
        '<header class="run">\n'
        f"<h1>{escape(apartment.name)}</h1>\n"
        f'<p class="subtitle">Q-learning run of {run.training.episodes:,} episodes, '
        f"{run.training.steps:,} moves, checked against the exact solution.</p>\n"
        f'<dl class="facts">\n{facts}\n</dl>\n</header>'
    )


def drawing(report: PageReport) -> str:
    head = '<section id="drawing-section"><h2>The apartment</h2>'
    if report.scene is None:
        return (
            f'{head}<div class="drawing" id="drawing"><p class="note" id="no-drawing">No drawing: '
            f"{escape(report.no_drawing or '')}.</p></div>"
            '<div class="info" id="room-info"></div><p class="status" id="route-text"></p></section>'
        )
    if not report.full:
        return (
            f'{head}<div class="drawing" id="drawing"><canvas id="big-drawing" role="img" '
            f'aria-label="{escape(report.scene.title)}"></canvas></div>'
            '<p class="note">Each room shaded by its learned value; dusty rooms outlined in brown.</p></section>'
        )
    svg = scene_svg(report.scene).split("\n", 1)[1]  # no XML declaration inside HTML
    return (
        f'{head}<p class="note">Hover a room for its values per door; click it for its greedy route.</p>'
        f'<div class="drawing" id="drawing">\n{svg}</div>'
        '<div class="info" id="room-info" aria-live="polite">Hover a room to see its values per door.</div>'
        '<p class="status" id="route-text"></p></section>'
    )


def controls(prefix: str, extra: str = "") -> str:
    return (
        f'<div class="controls">{extra}'
        f'<button type="button" id="{prefix}-first" title="first (Home)">|◀</button>'
        f'<button type="button" id="{prefix}-back" title="step back (←)">◀</button>'
        f'<button type="button" id="{prefix}-play" title="play or pause (space)">▶ play</button>'
        f'<button type="button" id="{prefix}-next" title="step (→)">▶</button>'
        f'<button type="button" id="{prefix}-last" title="last (End)">▶|</button>'
        f'<input type="range" id="{prefix}-slider" min="0" max="0" value="0" aria-label="position"></div>'
    )


def rollout_section() -> str:
    start = '<label>from <select id="rollout-start"></select></label>'
    return (
        '<section class="player" id="rollout" tabindex="0"><h2>Rollout</h2>'
        '<p class="note">The robot follows the learned greedy route from the room you choose.</p>'
        f'{controls("rollout", start)}<p class="status" id="rollout-status"></p>'
        '<p class="keys">keys: space play/pause · ← → step · Home/End</p></section>'
    )


def episodes_section(report: PageReport) -> str:
    trace = report.trace
    assert trace is not None
    shown = f"{len(trace.steps):,} moves" + (f" of {trace.moves:,}" if trace.left_out else "")
    return (
        '<section class="player" id="episodes" tabindex="0"><h2>The first episodes, move by move</h2>'
        f'<p class="note">Training itself, shown: the first {len(trace.starts)} episodes of this run ({shown}), '
        "as <code>dusty trace</code> prints them: the door it went through lights up, and the table (raw Q values) "
        "highlights the updated cell.</p>"
        f'{controls("episodes")}<p class="status" id="episodes-status"></p>'
        '<pre class="update" id="episodes-update"></pre>'
        f'<div class="scroll" id="episode-table">{player_table(report)}</div>'
        '<p class="keys">keys: space play/pause · ← → step · Home/End</p></section>'
    )


def player_table(report: PageReport) -> str:
    """The raw table the episode player fills in: every cell has its move's number in ``data-move``."""
    apartment = report.trained.apartment
    rewards = apartment.rewards
    names = apartment.rooms
    if len(names) <= PLAYER_MATRIX_ROOMS:
        return matrix(names, rewards, lambda move: ("0.0000", f' data-move="{move}"'))
    rows = []
    for room, name in enumerate(names):
        cells = "".join(
            f'<td class="row">→ {escape(names[other])}</td><td data-move="{m}">0.0000</td>'
            for m, other in rewards.exits(room)
        )
        rows.append(
            f'<tr data-room="{escape(name)}" data-sparse="1" hidden><th class="row">{escape(name)}</th>{cells}</tr>'
        )
    return "<table>" + "".join(rows) + "</table>"


def matrix(names: Sequence[str], rewards: Rewards, cell: Any, best: Any = None) -> str:
    """A room x room table in column blocks of ``BLOCK_COLUMNS``; ``cell(move)`` gives (text, attributes)."""
    n = len(names)
    slot: dict[tuple[int, int], int] = {}
    for index, pair in enumerate(rewards.pairs()):
        slot[pair] = index
    blocks = (
        [(0, n)] if n <= BLOCK_COLUMNS + 2 else [(s, min(n, s + BLOCK_COLUMNS)) for s in range(0, n, BLOCK_COLUMNS)]
    )
    out = []
    for start, stop in blocks:
        if len(blocks) > 1:
            out.append(f'<p class="block-title">columns {start + 1}–{stop} of {n}</p>')
        head = "".join(f"<th>{escape(names[c])}</th>" for c in range(start, stop))
        body = []
        for row in range(n):
            cells = []
            for column in range(start, stop):
                move = slot.get((row, column))
                if move is None:
                    cells.append('<td class="none">·</td>')
                    continue
                text, attributes = cell(move)
                strong = ' class="best"' if best is not None and best(move) else ""
                cells.append(f"<td{strong}{attributes}>{text}</td>")
            body.append(f'<tr><th class="row">{escape(names[row])}</th>{"".join(cells)}</tr>')
        out.append(f'<table><tr><th class="row">from \\ to</th>{head}</tr>{"".join(body)}</table>')
    return "\n".join(out)


def curve_section(report: PageReport, words: Words) -> str:
    curves = [c for c in report.curves if c]
    if not curves:
        return '<section id="curve"><h2>Learning curve</h2><p class="note">No check window ended.</p></section>'
    svg = curve_svg(curves, words.curve).split("\n", 1)[1]
    note = (
        f"Every one of the {len(curves)} runs (thin) and their median (thick)."
        if len(curves) > 1
        else "The largest error of the normalized table against the exact one, after each check window."
    )
    return f'<section id="curve"><h2>Learning curve</h2><p class="note">{note}</p><div class="curve">\n{svg}</div></section>'


def exact_section(report: PageReport) -> str:
    run = report.trained
    convergence = run.convergence
    assert convergence is not None
    names = run.apartment.rooms
    learned, exact = report.trained.policy, report.exact
    rows = []
    for room, name in enumerate(names):
        if room in set(run.apartment.dusty):
            mark, cls = "✓", "ok"
        elif not convergence.reachable[room]:
            mark, cls = "·", "none"
        else:
            mark, cls = ("✓", "ok") if convergence.optimal[room] else ("✗", "no")
        following = learned.greedy_next()[room]
        dusty = room in run.apartment.dusty
        best = "(dust)" if dusty else ", ".join(names[b] for b in exact.best_moves(room))
        move = "(dust)" if dusty else names[following] if following >= 0 else "—"
        rows.append(
            f'<tr data-room="{escape(name)}"><td class="{cls}">{mark}</td><td class="row">{escape(name)}</td>'
            f'<td class="row">{escape(move)}</td>'
            f'<td class="row">{escape(best)}</td></tr>'
        )
    return (
        '<section id="exact"><h2>Learned vs exact</h2>'
        f'<p class="note">The learned greedy move from each room against the exact optimal moves (✓ one of them, ✗ not).</p>'
        '<div class="scroll"><table><tr><th></th><th class="row">room</th><th class="row">learned move</th>'
        f'<th class="row">exact best moves</th></tr>{"".join(rows)}</table></div></section>'
    )


START_NOTE = "The start states' values (every dusty room dirty), over the largest of every state's. "
"""With ``clean: all``: what the tables of the page show."""


def table_section(report: PageReport) -> str:
    apartment = report.trained.apartment
    rewards = apartment.rewards
    norm = report.trained.policy.normalized()
    names = apartment.rooms
    starred: set[int] = set()
    for room in range(len(names)):
        slot_into = {other: m for m, other in reversed(rewards.exits(room))}  # the first move into each room
        starred.update(slot_into[other] for other in report.trained.policy.best_moves(room))
    if len(names) <= MATRIX_ROOMS:
        body = matrix(names, rewards, lambda move: (f"{norm[move]:.4f}", ""), lambda move: move in starred)
    else:
        rows = []
        for room, name in enumerate(names):
            cells = ", ".join(
                f"{escape(names[other])} {norm[m]:.4f}{'*' if m in starred else ''}" for m, other in rewards.exits(room)
            )
            rows.append(f'<tr><th class="row">{escape(name)}</th><td class="row">{cells}</td></tr>')
        body = f"<table>{''.join(rows)}</table>"
    return (
        '<section id="q-table"><h2>Normalized Q-table</h2>'
        f'<p class="note">{"" if report.trained.policy.tour is None else START_NOTE}'
        "Q / max Q; bold (or *): a best move from that room; · no door.</p>"
        f'<div class="scroll">{body}</div></section>'
    )


def page_json(report: PageReport, words: Words) -> str:
    """The run's numbers for the page's script, safe inside a script element."""
    return json.dumps(page_data(report, words), ensure_ascii=False, separators=(",", ":")).replace("</", "<\\/")


def page_data(report: PageReport, words: Words) -> dict[str, Any]:
    apartment = report.trained.apartment
    rewards = apartment.rewards
    dusty = set(apartment.dusty)
    if not report.full:
        return {"big": big_drawing(report.scene, apartment.dusty) if report.scene else None}
    data: dict[str, Any] = {"rooms": list(apartment.rooms), "dusty": [int(r in dusty) for r in range(rewards.n_rooms)]}
    routes = report.routes
    assert routes is not None and report.trace is not None
    reaching = [r for r in range(rewards.n_rooms) if routes[r].outcome in ("dust", "clean")]
    start = max(reaching, key=lambda r: (routes[r].moves, -r)) if reaching else 0
    trace = report.trace
    pairs = rewards.pairs()
    data.update(
        source=[a for a, _ in pairs],
        target=[b for _, b in pairs],
        norm=_rounded(report.trained.policy.normalized()),
        exact=_rounded(report.exact.normalized()),
        centers=[robot_spot(r, report.scene.kind) for r in report.scene.rooms] if report.scene else None,
        routes=[list(route.rooms) for route in routes],
        outcomes=[route.outcome for route in routes],
        start=start,
        trace={
            "starts": list(trace.starts),
            "steps": [
                {"move": move, "taken": taken, "value": value, "head": head, "lines": list(lines)}
                for (move, taken, value), (head, lines) in zip(player_steps(report), words.steps, strict=True)
            ],
        },
    )
    return data


def player_steps(report: PageReport) -> list[tuple[int, int, float]]:
    """Per traced step: the door chosen and the door taken (moves of the apartment) and the value the
    page's raw table shows for the chosen door after it. With ``clean: all`` the steps are moves of
    states (``model.tour``): each is the door of its room, and the table, being the start states',
    changes only at a step out of a start state (every dusty room dirty)."""
    trace = report.trace
    assert trace is not None
    tour = trace.tour
    if tour is None:
        return [(s.move, s.taken, s.value) for s in trace.steps]
    plain = report.trained.apartment.rewards
    shown: dict[int, float] = {}
    steps = []
    for s in trace.steps:
        move, taken = (tour.door_of(m, s.room, plain) for m in (s.move, s.taken))
        if s.room < tour.n_rooms:
            shown[move] = s.value
        steps.append((move, taken, shown.get(move, 0.0)))
    return steps


def robot_spot(room: Any, kind: str) -> list[float]:
    """Where the robot stands in a room: the middle of a tile, the right of a plan's box (off its label)."""
    y = room.y + room.height / 2
    x = room.x + room.width / 2 if kind != "plan" else room.x + room.width - min(14.0, room.width / 4)
    return [round(x, 2), round(y, 2)]


def _rounded(values: np.ndarray) -> list[float]:
    return [round(float(v), 6) for v in values]


def big_drawing(scene: Scene, dusty: Sequence[int]) -> dict[str, Any]:
    """The scene's room boxes and fills, compact, for the canvas of an apartment above ``FULL_ROOMS``."""
    palette: dict[str, int] = {}
    boxes: list[float] = []
    fills: list[int] = []
    for room in scene.rooms:
        boxes += [round(room.x, 1), round(room.y, 1), round(room.width, 1), round(room.height, 1)]
        fills.append(palette.setdefault(room.fill, len(palette)))
    return {
        "width": scene.width,
        "height": scene.height,
        "boxes": [int(b) if b == int(b) else b for b in boxes],
        "fills": fills,
        "palette": list(palette),
        "dusty": sorted(dusty),
    }
