"""The learning-curve chart of train --plot: axes, a log scale, every run and the median."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from conftest import copy_apartment

from dusty_cli.cli import app
from dusty_cli.drawing.chart import curve_svg, median_curve

NS = "{http://www.w3.org/2000/svg}"


def curves_of(svg: str) -> dict[str, list[tuple[float, float]]]:
    root = ET.fromstring(svg)
    out = {}
    for path in root.iter(NS + "path"):
        if path.get("class") == "curve":
            numbers = [float(n) for n in re.findall(r"-?\d+(?:\.\d+)?", path.get("d"))]
            out[path.get("data-name")] = list(zip(numbers[0::2], numbers[1::2]))
    return out


def test_one_run_is_one_falling_line_on_a_log_scale():
    svg = curve_svg([[(100, 0.1), (200, 0.01), (300, 0.001)]], "flat: learning curve")
    drawn = curves_of(svg)["run 1"]
    assert [x for x, _ in drawn] == sorted(x for x, _ in drawn)
    (_x1, y1), (_x2, y2), (_x3, y3) = drawn
    assert y1 < y2 < y3 and abs((y2 - y1) - (y3 - y2)) < 0.02  # each decade the same height
    texts = [t.text for t in ET.fromstring(svg).iter(NS + "text")]
    assert "episodes" in texts and "largest error vs the exact table (log scale)" in texts
    assert {"0.001", "0.01", "0.1"} <= set(texts) and "300" in texts


def test_several_runs_and_their_median():
    runs = [[(100, 0.4), (200, 0.04)], [(100, 0.1), (200, 0.01)], [(100, 0.2)]]
    assert median_curve(runs) == [(100, 0.2), (200, 0.025)]
    drawn = curves_of(curve_svg(runs, "three runs"))
    assert set(drawn) == {"run 1", "run 2", "run 3", "median"}


def test_train_plot_writes_the_curve_of_the_run_and_the_same_bytes_again(runner, workdir):
    path = copy_apartment(workdir, "seven_rooms")
    first = runner.invoke(app, ["train", path, "--plot", "curve.svg"])
    assert first.exit_code == 0, first.stderr
    data = (workdir / "curve.svg").read_bytes()
    runner.invoke(app, ["train", path, "--plot", "curve.svg"])
    assert (workdir / "curve.svg").read_bytes() == data
    assert len(curves_of(data.decode())["run 1"]) == 10  # 1000 episodes, a check every 100


def test_train_seeds_plot_draws_every_run_and_the_median(runner, workdir):
    path = copy_apartment(workdir, "five_rooms")
    result = runner.invoke(app, ["train", path, "--seeds", "4", "--episodes", "300", "--plot", "runs.svg"])
    assert result.exit_code == 0, result.stderr
    drawn = curves_of((workdir / "runs.svg").read_text(encoding="utf-8"))
    assert set(drawn) == {"run 1", "run 2", "run 3", "run 4", "median"}
