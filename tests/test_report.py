"""dusty report's page without a browser: self-contained, deterministic, small, the same run as train."""

import json
import re

import numpy as np
import pytest
from conftest import APARTMENTS

from dusty_cli import run
from dusty_cli.drawing.html import page
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.run.report import FULL_ROOMS, command_line, report
from dusty_cli.text.trace import page_words

SEVEN = APARTMENTS / "seven_rooms.yaml"


def made(apartment, flags=None, **options):
    options.setdefault("save_to", None)
    result = report(apartment, flags or {}, **options)
    return result, page(result, page_words(result))


def embedded(html: str) -> dict:
    found = re.search(r'<script type="application/json" id="dusty-data">(.*?)</script>', html, re.S)
    assert found is not None
    return json.loads(found.group(1))


@pytest.mark.parametrize("name", ["five_rooms", "seven_rooms"])
def test_the_page_of_a_bundled_apartment_is_small_and_asks_for_nothing(name):
    _, html = made(APARTMENTS / f"{name}.yaml")
    assert len(html.encode("utf-8")) < 300_000
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html)
    assert "@import" not in html and "url(http" not in html and "fetch(" not in html
    assert html.count("<script") == 2 and "<script src" not in html and "<link" not in html
    assert "Content-Security-Policy" in html


def test_the_same_run_gives_the_same_bytes():
    assert made(SEVEN, {"epsilon": 0.5})[1] == made(SEVEN, {"epsilon": 0.5})[1]


def test_the_page_shows_trains_run_and_drawing(tmp_path):
    policy = tmp_path / "policy.json"
    result, html = made(SEVEN, {"episodes": 300}, save_to=policy)
    trained = run.train(SEVEN, {"episodes": 300}, compare_exact=True, save_to=None)
    assert np.array_equal(result.trained.training.q, trained.training.q)
    assert json.loads(policy.read_text())["q"] == trained.policy.q.tolist()
    for room in result.trained.apartment.rooms:
        assert f'data-room="{room}"'.replace("'", "&#x27;") in html or f'data-room="{room}"' in html
    data = embedded(html)
    assert data["routes"] == [list(result.trained.policy.route(r).rooms) for r in range(7)]
    assert 'id="verdict"' in html and "greedy route optimal from" in html
    assert "dusty report" in html and "--episodes 300" in html


def test_the_episode_player_holds_the_traces_steps():
    from dusty_cli.run.trace import trace

    _result, html = made(SEVEN, {"epsilon": 0.3})
    traced = trace(SEVEN, {"epsilon": 0.3, "episodes": 3})
    steps = embedded(html)["trace"]["steps"]
    assert [s["value"] for s in steps] == [s.value for s in traced.steps[: len(steps)]]
    assert len(steps) == min(len(traced.steps), 400)


def test_seeds_draws_every_run_and_the_median():
    result, html = made(SEVEN, {"episodes": 300}, seeds=4)
    assert result.seeds is not None and len(result.curves) == 4
    assert [f'data-name="run {i}"' in html for i in range(1, 6)] == [True] * 4 + [False]
    assert 'data-name="median"' in html and "each of 4 runs" in html
    assert "--seeds 4" in html and "of 4 runs optimal from every room" in html


def test_the_command_line_reproduces_the_settings():
    result, _ = made(SEVEN, {"epsilon": 0.25, "epsilon_decay": "linear", "seed": 3})
    line = command_line("apartments/seven_rooms.yaml", result.trained.settings, "run.html", 5, True)
    assert line == (
        "dusty report apartments/seven_rooms.yaml --seed 3 --epsilon 0.25 --epsilon-decay linear --seeds 5 "
        "--out run.html --no-save"
    )


def test_a_room_name_cannot_break_out_of_the_page():
    apartment = parse_apartment('rooms: ["</script><b>x", "a&b"]\ndoors: [["</script><b>x", "a&b"]]\ndusty: ["a&b"]\n')
    _, html = made(apartment)
    assert "</script><b>" not in html
    assert embedded(html)["rooms"] == ["</script><b>x", "a&b"]


def grid(width, height):
    from plans import grid as grid_yaml

    return parse_apartment(grid_yaml(width, height), source=f"grid{width}x{height}.yaml")


def test_above_the_room_limit_the_page_keeps_drawing_curve_and_verdict():
    apartment = grid(34, 30)
    assert len(apartment.rooms) > FULL_ROOMS
    result, html = made(apartment, {"episodes": 200})
    assert result.trace is None and result.routes is None
    assert 'id="big-drawing"' in html and 'id="curve"' in html and 'id="verdict"' in html
    assert 'id="episodes"' not in html and 'id="q-table"' not in html and "leaves out" in html
    data = embedded(html)
    assert len(data["big"]["boxes"]) == 4 * len(apartment.rooms)
    # Bytes per room, so that 10^5 rooms stay under 5 MB (docs/drawings.md has the size of one).
    bigger = made(grid(60, 50), {"episodes": 200})[1]
    per_room = (len(bigger.encode()) - len(html.encode())) / (60 * 50 - len(apartment.rooms))
    assert per_room < 40 and len(html.encode()) - len(apartment.rooms) * per_room < 100_000


def chain(n):
    rooms = [f"r{i}" for i in range(n)]
    doors = ", ".join(f"[r{i}, r{i + 1}]" for i in range(n - 1))
    return parse_apartment(f"rooms: [{', '.join(rooms)}]\ndoors: [{doors}]\ndusty: [r{n - 1}]\n", source="chain.yaml")


def test_an_apartment_that_cannot_be_drawn_still_gets_its_page():
    result, html = made(chain(600), {"episodes": 50})
    assert result.scene is None and "give every room a position" in (result.no_drawing or "")
    assert 'id="no-drawing"' in html and 'id="episodes"' in html and 'id="q-table"' in html
    assert embedded(html)["centers"] is None
