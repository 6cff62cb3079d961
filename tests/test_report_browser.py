"""dusty report's page in a real browser: Debian's chromium, driven by Playwright for Python.

Skipped cleanly when Playwright or chromium is missing (CI installs both: .ci/run and the test extra).
Every request the page makes is routed here; anything but the file itself or a data: URL fails the test.
"""

import itertools
import json
import shutil
from pathlib import Path

import pytest
from conftest import APARTMENTS

from dusty_cli import run
from dusty_cli.drawing.html import page as html_page
from dusty_cli.run.report import report
from dusty_cli.run.trace import trace
from dusty_cli.text.trace import page_words, trace_json

sync_api = pytest.importorskip("playwright.sync_api")
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
if CHROMIUM is None:
    pytest.skip("chromium is not installed (apt-get install chromium)", allow_module_level=True)

ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
SEVEN = APARTMENTS / "seven_rooms.yaml"
FLAGS = {"epsilon": 0.5, "seed": 4}


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    policy = folder / "policy.json"
    result = report(SEVEN, FLAGS, out=folder / "run.html", save_to=policy)
    (folder / "run.html").write_text(html_page(result, page_words(result)), encoding="utf-8")
    return folder / "run.html", policy, result


@pytest.fixture
def opened(browser, made):
    path, _, _ = made
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    problems, outside = [], []
    page.on("console", lambda message: problems.append(message.text) if message.type == "error" else None)
    page.on("pageerror", lambda error: problems.append(str(error)))

    def guard(route):
        url = route.request.url
        if url.startswith(("file:", "data:")):
            route.continue_()
        else:
            outside.append(url)
            route.abort()

    page.route("**/*", guard)
    page.goto(path.as_uri())
    page.wait_for_selector("#rollout-status:not(:empty)")
    yield page
    context.close()
    assert problems == [], problems
    assert outside == [], outside


def test_it_loads_without_a_console_error_or_a_request(opened):
    assert opened.title().startswith("dusty report")
    assert opened.locator("#verdict").inner_text().startswith("greedy route optimal from")


def test_every_room_is_in_the_drawing(opened, made):
    drawn = opened.eval_on_selector_all("#drawing g.room", "nodes => nodes.map(n => n.getAttribute('data-room'))")
    assert sorted(drawn) == sorted(made[2].trained.apartment.rooms)
    for name in drawn:
        assert opened.locator(f'#drawing g.room[data-room="{name}"] rect').is_visible()


def test_hovering_a_room_shows_its_values_per_door(opened, made):
    opened.hover('#drawing g.room[data-room="hallway"]')
    text = opened.locator("#room-info").inner_text()
    policy = made[2].trained.policy
    for other, value in policy.row(0).items():
        assert f"→ {policy.rooms[other]}: {value:.4f}" in text


@pytest.mark.parametrize("room", ["kitchen", "hallway", "bathroom", "study", "children's room"])
def test_clicking_a_room_highlights_exactly_its_route(opened, made, room):
    _, policy, _ = made
    expected = run.route(policy_path=policy, start=room).routes[0]
    names = [run.route(policy_path=policy).policy.rooms[r] for r in expected.rooms]
    opened.click(f'#drawing g.room[data-room="{room}"]')
    lit = opened.eval_on_selector_all(
        "#drawing g.move.on-route", "nodes => nodes.map(n => [n.getAttribute('data-from'), n.getAttribute('data-to')])"
    )
    assert sorted(map(tuple, lit)) == sorted(itertools.pairwise(names))
    assert " → ".join(names) in opened.locator("#route-text").inner_text()


def test_stepping_the_episode_player_shows_the_traces_value_at_each_step(opened):
    traced = trace(SEVEN, {**FLAGS, "episodes": 3})
    steps = trace_json(traced)
    shown = opened.evaluate("JSON.parse(document.getElementById('dusty-data').textContent).trace.steps.length")
    assert shown == min(len(steps), 400)
    opened.focus("#episodes")
    for step in steps[:40]:
        opened.keyboard.press("ArrowRight")
        update = opened.locator("#episodes-update")
        assert float(update.get_attribute("data-value")) == step["value"]
        assert " ".join(step["update"].split()) in " ".join(update.inner_text().split())
        hit = opened.locator("#episode-table td.hit")
        assert hit.count() == 1 and float(hit.get_attribute("data-value")) == step["value"]
        assert opened.locator("#robot").get_attribute("data-room") == step["moved_to"]
        lit = opened.eval_on_selector_all(
            "#drawing .door.on-step",
            "nodes => nodes.map(n => [n.getAttribute('data-from'), n.getAttribute('data-to')])",
        )
        went = sorted([step["room"], step["moved_to"]])
        assert [sorted(pair) for pair in lit] == ([went] if went[0] != went[1] else [])


def test_the_rollout_player_reaches_the_dusty_room(opened, made):
    apartment = made[2].trained.apartment
    opened.select_option("#rollout-start", label="kitchen")
    opened.click("#rollout-last")
    status = opened.locator("#rollout-status")
    assert status.get_attribute("data-done") == "dust"
    assert status.get_attribute("data-room") in [apartment.rooms[r] for r in apartment.dusty]
    opened.click("#rollout-first")
    assert status.get_attribute("data-room") == "kitchen"
    opened.click("#rollout-play")
    opened.locator("#rollout-status[data-done='dust']").wait_for()
    assert opened.locator("#robot").get_attribute("data-room") == status.get_attribute("data-room")


def test_the_players_answer_the_keyboard(opened):
    opened.focus("#rollout")
    opened.keyboard.press("End")
    assert opened.locator("#rollout-status").get_attribute("data-done") == "dust"
    opened.keyboard.press("Home")
    assert opened.locator("#rollout-slider").input_value() == "0"


def test_it_prints_to_a_clean_pdf(opened, tmp_path):
    pdf = opened.pdf(path=str(tmp_path / "run.pdf"), print_background=False)
    assert pdf[:5] == b"%PDF-" and len(pdf) > 10_000
    opened.emulate_media(media="print")
    assert not opened.locator(".controls").first.is_visible() and not opened.locator("#episodes").is_visible()
    assert opened.locator("#drawing svg").is_visible() and opened.locator("#q-table").is_visible()


def test_the_json_in_the_page_is_the_runs(opened, made):
    data = opened.evaluate("JSON.parse(document.getElementById('dusty-data').textContent)")
    assert data["rooms"] == list(made[2].trained.apartment.rooms)
    assert json.dumps(data["routes"]) == json.dumps([list(r.rooms) for r in made[2].routes])


def test_a_page_without_a_drawing_still_plays(browser, tmp_path):
    from test_report import chain

    result = report(chain(600), {"episodes": 50}, save_to=None)
    path = tmp_path / "chain.html"
    path.write_text(html_page(result, page_words(result)), encoding="utf-8")
    page = browser.new_page()
    problems = []
    page.on("pageerror", lambda error: problems.append(str(error)))
    page.on("console", lambda message: problems.append(message.text) if message.type == "error" else None)
    page.goto(path.as_uri())
    page.focus("#episodes")
    page.keyboard.press("ArrowRight")
    assert page.locator("#episodes-update").inner_text()
    assert page.locator("#no-drawing").is_visible() and problems == []
    page.close()
