"""The renderers: tables split into blocks that fit, routes, the settings line, JSON, the progress bar."""

import io

import pytest
from rich.console import Console

from conftest import APARTMENTS
from dusty_cli import run
from dusty_cli.progress import progress_bar
from dusty_cli.render import (
    listing,
    number,
    print_matrix,
    print_training,
    q_tables,
    route_text,
    settings_text,
    training_json,
)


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
    assert text.count("*") == sum(len(report.policy.best_moves(room)) for room in range(7))


def test_below_forty_columns_a_line_says_what_was_left_out(report):
    text = table_text(report, 20)
    assert text.endswith("Normalized Q: 7 of 7 columns do not fit 20 columns; widen the terminal or use --json\n")


def test_route_text_names_ties_in_room_order_and_counts_moves(report):
    policy = report.policy
    rooms = policy.rooms
    assert route_text(policy, policy.route(rooms.index("children's room"))) == "children's room: already there (dusty room)"
    assert route_text(policy, policy.route(rooms.index("bedroom"))) == "bedroom → children's room (1 move)"
    living = route_text(policy, policy.route(rooms.index("living room")))
    assert living == "living room → study → children's room (2 moves; via bedroom or study)"


def test_a_tie_on_the_last_move_is_not_described_as_via_the_dusty_room():
    from dusty_cli.apartment import parse_apartment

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
        "0.95", "0.0001", "0.9999999", "0.99999999999"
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
    assert bad.advice is not None and bad.advice.episodes >= 6 and bad.advice.reason == "not optimal"
    out = console()
    print_training(out, bad)
    advice = [line for line in out.file.getvalue().splitlines() if line.startswith("Advice: ")]
    assert advice == [
        f"Advice: Not every room's greedy move is optimal yet; try --episodes {bad.advice.episodes} "
        f"--max-steps {bad.advice.max_steps}."
    ]
    assert training_json(bad)["advice"]["episodes"] == bad.advice.episodes


def test_an_unconverged_exact_solution_is_not_used_to_judge_routes(monkeypatch):
    import dusty_cli.solver as solver

    real = solver.solve
    monkeypatch.setattr(run, "exact_solution", lambda rewards, gamma: real(rewards, gamma, max_iterations=2))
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
    assert "training" in terminal.file.getvalue()


def test_no_progress_bar_when_disabled():
    with progress_bar(console(), False) as factory:
        assert factory is None
