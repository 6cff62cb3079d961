"""dusty report's page of a ``clean: all`` run in real headless chromium: the players walk tours.

Skipped cleanly when Playwright or chromium is missing, as tests/test_report_browser.py is.
"""

import shutil
from pathlib import Path

import pytest

from dusty_cli.drawing.html import page as html_page
from dusty_cli.model.apartment import parse_apartment
from dusty_cli.run.report import report
from dusty_cli.text.trace import page_words, trace_json

sync_api = pytest.importorskip("playwright.sync_api")
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if Path("/usr/bin/chromium").exists() else None)
if CHROMIUM is None:
    pytest.skip("chromium is not installed (apt-get install chromium)", allow_module_level=True)

FLAT = """\
rooms: [hallway, kitchen, bathroom, bedroom, living room]
doors: [[hallway, kitchen], [hallway, bathroom], [hallway, bedroom], [bedroom, living room]]
dusty: [kitchen, bathroom, living room]
"""
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking"]


@pytest.fixture(scope="module")
def opened(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tour")
    apartment = parse_apartment(FLAT, source="flat.yaml")
    made = report(apartment, {"episodes": 3000, "seed": 2}, out=folder / "tour.html", save_to=None, clean="all")
    path = folder / "tour.html"
    path.write_text(html_page(made, page_words(made)), encoding="utf-8")
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1000})
        problems = []
        page.on("console", lambda message: problems.append(message.text) if message.type == "error" else None)
        page.on("pageerror", lambda error: problems.append(str(error)))
        page.goto(path.as_uri())
        page.wait_for_selector("#rollout-status:not(:empty)")
        yield page, made
        assert problems == [], problems
        browser.close()


def test_the_page_says_tours_and_makes_itself_again_with_clean_all(opened):
    page, made = opened
    assert "--clean all" in made.command
    assert page.locator("#verdict").inner_text().startswith("greedy tour shortest from 5 of 5 rooms")
    assert "The start states' values (every dusty room dirty)" in page.locator("#q-table").inner_text()


def test_the_rollout_walks_the_whole_tour(opened):
    page, made = opened
    page.select_option("#rollout-start", label="hallway")
    page.click("#rollout-last")
    status = page.locator("#rollout-status")
    assert "every dusty room clean: the robot is done" in status.inner_text()
    route = made.trained.policy.route(0)
    assert status.inner_text().startswith(f"step {route.moves} of {route.moves}")
    assert status.get_attribute("data-room") == made.trained.apartment.rooms[route.rooms[-1]]
    page.click('#drawing g.room[data-room="hallway"]')
    assert page.locator("#route-text").inner_text().startswith("greedy tour from hallway: hallway → ")


def test_the_episode_player_moves_the_robot_room_by_room_and_names_the_dirty_rooms(opened):
    page, made = opened
    steps = trace_json(made.trace)
    page.focus("#episodes")
    for step in steps[:30]:
        page.keyboard.press("ArrowRight")
        assert page.locator("#robot").get_attribute("data-room") == step["moved_to"]
        head = page.locator("#episodes-update").inner_text()
        assert " ".join(step["update"].split()) in " ".join(head.split())
        assert "dirty]" in head or "all clean]" in head
