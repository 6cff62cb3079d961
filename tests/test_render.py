"""The renderers: tables split into blocks that fit, routes, the settings line, JSON, the progress bar."""

import io

import pytest
from conftest import APARTMENTS, unwrapped
from rich.console import Console

from dusty_cli import run
from dusty_cli.names import listing
from dusty_cli.run import training
from dusty_cli.text.lines import number
from dusty_cli.text.progress import progress_bar
from dusty_cli.text.render import (
    print_training,
    q_tables,
    route_text,
    training_json,
)
from dusty_cli.text.summary import settings_text
from dusty_cli.text.tables import print_matrix


def console(width=100):
    return Console(file=io.StringIO(), width=width, color_system=None, highlight=False)


@pytest.fixture(scope="module")
def report():
    return run.train(APARTMENTS / "seven_rooms.yaml")


def table_text(report, width) -> str:
    out = console(width)
    print_matrix(out, *q_tables(out, report.policy, "Normalized Q"))
    return out.file.getvalue()


def test_the_table_labels_rows_and_columns_with_room_names_and_marks_the_best_move(report):
    lines = table_text(report, 100).splitlines()
    header = next(line for line in lines if "hallway" in line and "study" in line)
    assert header.split()[3:6] == ["hallway", "bathroom", "bedroom"]
    kitchen = next(line for line in lines if line.strip().startswith("kitchen"))
    assert kitchen.split()[1:] == ["·", "·", "·", "·", "0.9025*", "·", "·"]


@pytest.mark.parametrize("width", [40, 50, 60, 76])
def test_a_narrow_console_gets_column_blocks_with_every_value_and_star(report, width):
    text = table_text(report, width)
    assert max(len(line) for line in text.splitlines()) <= width and "…" not in text
    kitchen = [cell for line in text.splitlines() if line.strip().startswith("kitchen") for cell in line.split()[1:]]
    assert kitchen == ["·", "·", "·", "·", "0.9025*", "·", "·"]
    assert text.count("*") == 8  # one best move per room, two from the living room (a tie)


def test_below_forty_columns_a_line_says_what_was_left_out(report):
    text = table_text(report, 20)
    assert unwrapped(text).endswith(
        "Normalized Q: 7 of 7 columns do not fit 20 columns; widen the terminal or use --json\n"
    )


def test_route_text_names_ties_in_room_order_and_counts_moves(report):
    policy = report.policy
    rooms = policy.rooms
    assert (
        route_text(policy, policy.route(rooms.index("children's room")))
        == "children's room: already there (dusty room)"
    )
    assert route_text(policy, policy.route(rooms.index("bedroom"))) == "bedroom → children's room (1 move)"
    living = route_text(policy, policy.route(rooms.index("living room")))
    assert living == "living room → study → children's room (2 moves; via bedroom or study)"


def test_a_tie_on_the_last_move_is_not_described_as_via_the_dusty_room():
    from dusty_cli.model.apartment import parse_apartment

    apartment = parse_apartment("rooms: [a, b, c, d]\ndoors: [[a, b], [b, c], [b, d]]\ndusty: [c, d]\n")
    report = run.solve(apartment)
    text = route_text(report.policy, report.policy.route(0))
    assert text == "a → b → c (2 moves; from b equally good: c or d)"


def test_settings_line_shows_the_apartment_and_every_setting(report):
    assert settings_text(report.apartment, report.settings) == (
        "Seven-room test apartment: 7 rooms, 8 doors, dust in children's room | "
        "alpha=0.8 gamma=0.95 episodes=1000 max_steps=100 seed=0 epsilon=1"
    )


def test_numbers_are_short_but_never_rounded_into_another_value():
    assert (number(0.95), number(1e-4), number(0.9999999), number(0.99999999999)) == (
        "0.95",
        "0.0001",
        "0.9999999",
        "0.99999999999",
    )


def test_listing_names_a_few_and_counts_the_rest():
    assert listing(["a"]) == "a" and listing(["a", "b", "c"]) == "a, b, c"
    assert listing(["a", "b", "c", "d", "e"]) == "a, b, c and 2 more"


def test_training_json_lists_only_existing_moves_at_full_precision(report):
    data = training_json(report)
    assert set(data["q"]["kitchen"]) == {"living room"}
    assert data["routes"]["children's room"] == ["children's room"]
    assert data["routes"]["hallway"] == ["hallway", "bedroom", "children's room"]
    assert max(v for row in data["q"].values() for v in row.values()) == 1.0
    assert data["q"]["hallway"]["bedroom"] == float(report.policy.row(0)[2])
    assert data["saved_to"] is None and data["advice"] is None


def test_advice_appears_when_training_is_not_good_enough():
    bad = run.train(APARTMENTS / "seven_rooms.yaml", {"episodes": 3})
    # 20 x 7 rooms x 3 doors to the farthest dust (bathroom); max_steps stays at least what it was
    assert bad.advice == run.Advice(episodes=420, max_steps=100, reason="not optimal")
    out = console()
    print_training(out, bad)
    advice = [line for line in out.file.getvalue().splitlines() if line.startswith("Advice: ")]
    assert advice == [
        f"Advice: Not every room's greedy move is optimal yet; try --episodes {bad.advice.episodes} "
        f"--max-steps {bad.advice.max_steps}."
    ]
    assert training_json(bad)["advice"]["episodes"] == bad.advice.episodes


def test_advice_numbers_round_up_to_two_digits_and_distance_counts_doors():
    from dusty_cli.model.apartment import parse_apartment

    assert [training.round_up(v) for v in (7, 99, 421, 12_345)] == [7, 99, 430, 13_000]
    line = parse_apartment("rooms: [a, b, c, d]\ndoors: [[a, b], [b, c], [c, d]]\ndusty: [a]\n")
    assert run.farthest_dust(line) == 3


def test_advice_when_early_stopping_reaches_its_cap():
    capped = run.train(APARTMENTS / "five_rooms.yaml", {"until_converged": True, "episodes": 150, "tol": 1e-9})
    assert not capped.training.stopped_early and capped.convergence.all_optimal
    assert capped.advice.reason == "cap reached"
    out = console()
    print_training(out, capped)
    assert "Advice: The table had not settled when the episode cap was reached; try --episodes" in out.file.getvalue()


def test_no_advice_when_every_room_is_optimal(report):
    assert report.convergence.all_optimal and report.advice is None


def test_a_long_route_shows_its_ends_and_many_ties_are_counted():
    from dusty_cli.model.apartment import parse_apartment

    rooms = [f"r{i}" for i in range(20)]
    doors = ", ".join(f"[r{i}, r{i + 1}]" for i in range(19))
    line = parse_apartment(f"rooms: [{', '.join(rooms)}]\ndoors: [{doors}]\ndusty: [r19]\n")
    solved = run.solve(line)
    text = route_text(solved.policy, solved.policy.route(0))
    assert text == "r0 → r1 → r2 → r3 → r4 → … 10 more … → r15 → r16 → r17 → r18 → r19 (19 moves)"
    from dusty_cli.run.generate import grid_plan

    grid = run.solve(parse_apartment(grid_plan(5, 5, dusty_rooms=["r5c5"]).to_yaml()))
    assert route_text(grid.policy, grid.policy.route(0)) == (
        "r1c1 → r1c2 → r1c3 → r1c4 → r1c5 → r2c5 → r3c5 → r4c5 → r5c5 "
        "(8 moves; via r1c2 or r2c1; from r1c2 via r1c3 or r2c2; from r1c3 via r1c4 or r2c3; 1 more tie)"
    )


def test_an_unconverged_exact_solution_is_not_used_to_judge_routes(monkeypatch):
    import dusty_cli.learning.solver as solver

    real = solver.solve
    monkeypatch.setattr(
        training, "exact_solution", lambda rewards, gamma, **options: real(rewards, gamma, max_iterations=2, **options)
    )
    out = console()
    print_training(out, run.train(APARTMENTS / "seven_rooms.yaml"))
    text = out.file.getvalue()
    assert "✓" not in text and "✗" not in text
    assert "Convergence: not judged; the exact solution did not converge within 2 iterations" in text


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_the_progress_bar_appears_only_after_its_delay():
    clock = Clock()
    terminal = Console(file=io.StringIO(), width=80, force_terminal=True, color_system=None)
    with progress_bar(terminal, True, after=1.0, clock=clock) as factory:
        report = factory(1000)
        report(100)
        assert terminal.file.getvalue() == ""  # before the delay: nothing
        clock.now = 2.0
        report(500)
    assert "training" in terminal.file.getvalue() and "500/1000" in terminal.file.getvalue()


@pytest.mark.parametrize(
    "as_json, terminal, environ, shown",
    [
        (False, True, {}, True),
        (True, True, {}, False),
        (False, False, {}, False),
        (False, True, {"CI": "true"}, False),
        (False, True, {"CI": ""}, True),
    ],
)
def test_a_bar_is_offered_only_on_a_terminal_outside_ci_and_not_for_json(as_json, terminal, environ, shown):
    from dusty_cli.text.progress import wanted

    assert wanted(as_json, terminal, environ) is shown


def test_no_progress_bar_when_disabled():
    with progress_bar(console(), False) as factory:
        assert factory is None


def test_above_thirty_rooms_train_prints_a_summary_with_routes_from_evenly_spaced_rooms():
    from dusty_cli.model.apartment import parse_apartment
    from dusty_cli.run.generate import grid_plan

    apartment = parse_apartment(grid_plan(6, 6, seed=0).to_yaml(), source="grid.yaml")
    report = run.train(apartment, {"episodes": 300})
    out = console(100)
    print_training(out, report)
    lines = unwrapped(out.file.getvalue()).splitlines()
    assert lines[3] == (
        "36 rooms is more than 30: showing a summary instead of the table. 'dusty route --from ROOM' gives any "
        "room's route; --json gives every value."
    )
    assert "from \\ to" not in out.file.getvalue()
    heading = next(i for i, line in enumerate(lines) if line.startswith("Greedy routes from 5 of 36 rooms"))
    starts = [line.split()[1] for line in lines[heading + 1 : heading + 6]]
    assert starts == [apartment.rooms[i] for i in (0, 9, 18, 26, 35)]


def test_a_file_name_with_terminal_escapes_is_printed_escaped(workdir):
    from dusty_cli.text.show import print_apartment

    odd = workdir / "flat\x1b]0;pwned\x07.yaml"
    odd.write_text("rooms: [a, b]\ndoors: [[a, b]]\ndusty: [b]\n", encoding="utf-8")
    out = console()
    print_apartment(out, run.show(str(odd)))
    first = unwrapped(out.file.getvalue()).splitlines()[0]
    assert "\x1b" not in out.file.getvalue() and "\x07" not in out.file.getvalue()
    assert "flat\\x1b]0;pwned\\x07.yaml" in first
