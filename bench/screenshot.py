"""The README's screenshot of dusty report's page: docs/report.png, taken with Debian's chromium.

    python bench/screenshot.py [OUT.png]

It writes the page of ``dusty report apartments/seven_rooms.yaml --no-save`` to a temporary
folder, opens it in headless chromium (Playwright for Python, the ``test`` extra), clicks the
kitchen (its greedy route lights up), steps the episode player a few moves and saves a
screenshot. Screenshots are not byte-stable, so no test compares one.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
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


def main(out: Path) -> None:
    from playwright.sync_api import sync_playwright

    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    with tempfile.TemporaryDirectory() as folder:
        page_path = Path(folder) / "run.html"
        (Path(folder) / "apartments").mkdir()
        shutil.copy(ROOT / "apartments" / "seven_rooms.yaml", Path(folder) / "apartments")
        command = [sys.executable, "-m", "dusty_cli", "report", "apartments/seven_rooms.yaml", "--out", "run.html"]
        path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
        subprocess.run([*command, "--no-save"], check=True, cwd=folder, env={**os.environ, "PYTHONPATH": path})
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=chromium, args=ARGS)
            page = browser.new_page(viewport={"width": 1280, "height": 860}, device_scale_factor=1)
            page.route(
                "**/*", lambda route: route.continue_() if route.request.url.startswith("file:") else route.abort()
            )
            page.goto(page_path.as_uri())
            for _ in range(6):
                page.click("#episodes-next")
            page.click('#drawing g.room[data-room="kitchen"]')
            page.click("#rollout-next")
            page.hover('#drawing g.room[data-room="living room"]')
            page.wait_for_timeout(400)  # the robot's short move animation
            page.screenshot(path=str(out))
            browser.close()
    print(f"wrote {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "report.png")
