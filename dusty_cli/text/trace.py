"""``dusty trace`` for people and scripts: each move as a line group in the article's notation.

Every number printed is one the trace recorded from the loop (``run.trace``); this module only
writes them out. The update line reads as the article writes it, e.g.
``Q(hallway, bedroom) = (1 − 0.8)·0 + 0.8·(0 + 0.95·max[Q(bedroom, hallway), Q(bedroom, living room)])``
followed by the same with the values filled in and the result.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import Any

from rich.console import Console
from rich.text import Text

from dusty_cli.drawing.html import Words
from dusty_cli.names import plural
from dusty_cli.run.report import PageReport
from dusty_cli.run.trace import TraceReport, TraceStep
from dusty_cli.text.lines import Line, print_wrapped
from dusty_cli.text.render import TABLE_ROOMS
from dusty_cli.text.summary import settings_text, verdict_text
from dusty_cli.text.tables import matrix_tables, print_matrix

MAX_LISTED = 4
"""A ``max[…]`` or ``mean[…]`` over more doors than this is written 'max over N doors of Q(room, ·)'."""

INDENT = "      "


def value(x: float) -> str:
    """A value as the trace writes it: at most 4 significant digits, a true minus sign."""
    text = f"{x:.4g}"
    if "e" in text:
        text = f"{x:.3e}"
    return text.replace("-", "−")


class Writer:
    """Writes one report's steps, knowing its room names and moves."""

    def __init__(self, report: TraceReport) -> None:
        self.report = report
        self.rooms = report.apartment.rooms
        self.tour = report.tour
        rewards = report.apartment.rewards if report.tour is None else report.tour.rewards
        pairs = rewards.pairs()
        self.n = len(self.rooms)
        self.source = [a for a, _ in pairs]
        self.into = [b for _, b in pairs]
        """The state each move leads to."""
        self.target = [b % self.n for b in self.into]
        """The room each move goes into (with ``clean: all``, the room of the state it leads to)."""
        self.learner = report.settings.learner

    def state(self, state: int) -> str:
        """A state for people: its room, and with ``clean: all`` the dusty rooms still dirty there."""
        room = self.rooms[state % self.n]
        if self.tour is None:
            return room
        dirty = self.tour.dirty(state)
        return f"{room} [{', '.join(self.rooms[d] for d in dirty)} dirty]" if dirty else f"{room} [all clean]"

    def q(self, move: int, table: str = "") -> str:
        return f"Q{('_' + table) if table else ''}({self.state(self.source[move])}, {self.rooms[self.target[move]]})"

    def listed(self, kind: str, step: TraceStep, table: str = "") -> str:
        """'max[Q(b, a), Q(b, c)]', or 'max over 12 doors of Q(b, ·)'."""
        if len(step.ahead_moves) > MAX_LISTED:
            room = self.state(self.into[step.taken])
            name = f"Q_{table}" if table else "Q"
            return f"{kind} over {len(step.ahead_moves)} doors of {name}({room}, ·)"
        return f"{kind}[{', '.join(self.q(m, table) for m in step.ahead_moves)}]"

    def symbolic_ahead(self, step: TraceStep) -> str:
        if not step.ahead_moves:
            return "0"
        if self.learner == "sarsa":
            return self.q(step.next_move)
        if self.learner == "expected-sarsa":  # both over the same doors: named once, by the room
            e, room = value(step.epsilon), self.state(self.into[step.taken])
            return f"((1 − {e})·max Q({room}, ·) + {e}·mean Q({room}, ·))"
        if self.learner == "double-q":
            other = "B" if step.table == "A" else "A"
            return f"{self.q(step.next_move, other)}"
        return self.listed("max", step)

    def numeric_ahead(self, step: TraceStep) -> str:
        if self.learner == "expected-sarsa" and step.ahead_moves:
            e = value(step.epsilon)
            mean = sum(step.ahead_values) / len(step.ahead_values)
            return f"((1 − {e})·{value(max(step.ahead_values))} + {e}·{value(mean)})"
        return value(step.ahead)

    def update(self, step: TraceStep) -> list[str]:
        """The update in the article's notation, then with the values filled in, then its result."""
        a, g, r = value(step.alpha), value(self.report.settings.gamma), value(step.reward)
        target = self.q(step.move, step.table)
        keep = f"(1 − {a})·{value(step.old)} + " if step.alpha != 1.0 else ""
        head = f"{target} = {keep}{a}·({r} + {g}·{self.symbolic_ahead(step)})"
        kept = f"(1 − {a})·{value(step.old)} + " if step.alpha != 1.0 and step.old != 0.0 else ""
        filled = f"= {kept}{a}·({r} + {g}·{self.numeric_ahead(step)}) = {value(step.new)}"
        lines = [head, " " * len(target) + " " + filled]
        if self.learner == "double-q":
            lines.append(f"{self.q(step.move)} = (Q_A + Q_B)/2 = {value(step.value)}")
        return lines

    def choice(self, step: TraceStep) -> str:
        eps = value(step.epsilon)
        if step.choice == "walk":
            return "your walk"
        if step.choice == "chosen":
            return "chosen at the last move (SARSA)"
        if step.draw is None:
            return f"explored (ε = {eps})"
        if step.choice == "explore":
            return f"explored (u = {value(step.draw)} < ε = {eps})"
        tie = f", {step.tied} tied, one drawn" if step.tied > 1 else ""
        return f"greedy (u = {value(step.draw)} ≥ ε = {eps}{tie})"

    def lines(self, step: TraceStep) -> list[str]:
        chosen_to = self.rooms[self.target[step.move]]
        head = (
            f"{step.episode}.{step.step}  {self.state(step.room)} → {chosen_to}  {self.choice(step)}  "
            f"reward {value(step.reward)}"
        )
        out = [head]
        if step.slip_draw is not None:
            made = self.rooms[self.target[step.taken]]
            p, u = value(step.slip), value(step.slip_draw)
            out.append(
                f"{INDENT}slipped (u = {u} < slip {p}): a random door took it to {made}"
                if step.slipped
                else f"{INDENT}the floor held (u = {u} ≥ slip {p})"
            )
        if self.learner == "double-q":
            other = "B" if step.table == "A" else "A"
            best = f"; Q_{other} values Q_{step.table}'s best move out of {self.rooms[self.target[step.taken]]}"
            out.append(f"{INDENT}coin: table {step.table} is updated{best if step.next_move >= 0 else ''}")
        if self.learner == "sarsa" and step.next_move >= 0:
            out.append(f"{INDENT}next move chosen: {self.rooms[self.target[step.next_move]]}")
        if self.tour is not None:
            out.extend(self.cleaning(step))
        out.extend(INDENT + line for line in self.update(step))
        if step.ended == "clean":
            out.append(f"{INDENT}every dusty room clean: episode {step.episode} ends after {plural(step.step, 'move')}")
        elif step.ended == "dust":
            out.append(f"{INDENT}found dust: episode {step.episode} ends after {plural(step.step, 'move')}")
        elif step.ended == "max steps":
            out.append(f"{INDENT}max_steps reached: episode {step.episode} ends")
        elif step.ended == "no door":
            out.append(f"{INDENT}no door out of {self.rooms[self.target[step.taken]]}: the episode ends")
        return out

    def cleaning(self, step: TraceStep) -> list[str]:
        """With ``clean: all``: a line when the move made cleans a room."""
        assert self.tour is not None
        before, after = self.tour.dirty(step.room), self.tour.dirty(self.into[step.taken])
        if before == after:
            return []
        left = ", ".join(self.rooms[d] for d in after)
        return [f"{INDENT}cleans {self.rooms[self.target[step.taken]]}" + (f"; {left} still dirty" if left else "")]

    def dirty(self, state: int) -> list[str]:
        assert self.tour is not None
        return [self.rooms[d] for d in self.tour.dirty(state)]


def print_trace(console: Console, report: TraceReport) -> None:
    """The trace for people: the settings, each move as a line group, then the table it ends with."""
    writer = Writer(report)
    s = report.settings
    print_wrapped(console, settings_text(report.apartment, s))
    if report.walk:
        walk = " → ".join(report.apartment.rooms[r] for r in report.walk)
        what = f"{plural(s.episodes, 'replay')} of the walk {walk}"
    else:
        what = plural(s.episodes, "episode")
    console.print(Line(f"Trace of {what}: {plural(report.moves, 'move')}"))
    shown = 0
    for step in report.steps:
        if step.step == 1:
            console.print()
            start = report.starts[step.episode - 1]
            console.print(Line(f"Episode {step.episode} starts in {writer.state(start)}.", style="bold"))
        for line in writer.lines(step):
            for piece in wrapped(line, console.width):
                console.print(Line(piece), soft_wrap=True)
        shown += 1
    console.print()
    if report.left_out:
        console.print(Line(f"{plural(report.left_out, 'more move')} not shown (--moves {shown})."))
    print_raw_table(console, report)


def wrapped(line: str, width: int) -> list[str]:
    """A long line cut at spaces to ``width``, its continuations indented under the line's text."""
    if len(line) <= width:
        return [line]
    lead = len(line) - len(line.lstrip(" "))
    hang = " " * (lead + 4)
    return textwrap.wrap(
        line.strip(),
        width=max(width, 40),
        initial_indent=" " * lead,
        subsequent_indent=hang,
        break_long_words=False,
        break_on_hyphens=False,
    )


def print_raw_table(console: Console, report: TraceReport) -> None:
    """The table after the traced episodes, raw values (as ``train --episodes N --json`` would give them)."""
    rooms = report.apartment.rooms
    episodes = report.settings.episodes
    title = f"Q after {plural(episodes, 'episode')}, raw values (train --episodes {episodes}'s table)"
    q = report.table
    if report.tour is not None:
        title = f"Q of the start states (every dusty room dirty) after {plural(episodes, 'episode')}, raw values"
    if len(rooms) > TABLE_ROOMS:
        print_wrapped(console, f"{title}: {len(rooms)} rooms, too many to print; use --json")
        return
    rows: list[dict[int, float]] = [{} for _ in rooms]
    for move, (a, b) in enumerate(report.apartment.rewards.pairs()):
        rows[a][b] = float(q[move])

    def cell(row: int, column: int) -> Text:
        if column not in rows[row]:
            return Text("· ", style="dim")
        return Text(f"{rows[row][column]:.4f} ")

    tables, left_out = matrix_tables(console, title, rooms, cell, 7)
    print_matrix(console, tables, left_out)


def step_json(writer: Writer, step: TraceStep) -> dict[str, Any]:
    rooms, target = writer.rooms, writer.target
    names: Sequence[str] = [rooms[target[m]] for m in step.ahead_moves]
    tour = {}
    if writer.tour is not None:  # clean: all: the dirty rooms before the move and after the move made
        tour = {"dirty": writer.dirty(step.room), "dirty_after": writer.dirty(writer.into[step.taken])}
    return {
        "episode": step.episode,
        "step": step.step,
        "room": rooms[step.room % writer.n],
        "move": rooms[target[step.move]],
        "moved_to": rooms[target[step.taken]],
        **tour,
        "choice": step.choice,
        "explored": step.choice == "explore",
        "epsilon_draw": step.draw,
        "epsilon": step.epsilon,
        "alpha": step.alpha,
        "slip_draw": step.slip_draw,
        "slipped": step.slipped,
        "reward": step.reward,
        "old": step.old,
        "new": step.new,
        "value": step.value,
        "terms": {
            "ahead": dict(zip(names, step.ahead_values)),
            "bootstrap": step.ahead,
            "next_move": rooms[target[step.next_move]] if step.next_move >= 0 else None,
            "table": step.table or None,
        },
        "update": " ".join(line.strip() for line in writer.update(step)),
        "ended": step.ended or None,
    }


def trace_json(report: TraceReport) -> list[dict[str, Any]]:
    """The steps shown, as a list of step objects."""
    writer = Writer(report)
    return [step_json(writer, step) for step in report.steps]


def page_words(report: PageReport) -> Words:
    """What ``dusty report``'s page says in words: the same as the terminal's train and trace."""
    run = report.trained
    convergence = run.convergence
    assert convergence is not None
    verdict = verdict_text(convergence, tours=run.apartment.clean == "all")
    if report.seeds is not None:
        seeds = report.seeds
        verdict += f"; {seeds.optimal_runs} of {plural(seeds.count, 'run')} optimal from every room"
    steps: tuple[tuple[str, tuple[str, ...]], ...] = ()
    if report.trace is not None:
        writer = Writer(report.trace)
        steps = tuple(
            (lines[0], tuple(line.removeprefix(INDENT) for line in lines[1:]))
            for lines in (writer.lines(step) for step in report.trace.steps)
        )
    curve = f"{run.apartment.name}: largest error vs {run.reference}"
    return Words(settings_text(run.apartment, run.settings, run.window), verdict, convergence.all_optimal, steps, curve)
