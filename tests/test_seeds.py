"""learning.seeds: several runs on their own seeds give the same results in processes as one by one."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import grid_rewards

from dusty_cli.learning import seeds
from dusty_cli.learning.seeds import train_each, workers_for
from dusty_cli.learning.trainer import train
from dusty_cli.model.settings import Settings
from dusty_cli.run.common import spawned


def same(first, second) -> bool:
    return np.array_equal(first.q, second.q) and (
        first.steps,
        first.episodes,
        first.curve,
        first.stopped_early,
        first.earned,
    ) == (second.steps, second.episodes, second.curve, second.stopped_early, second.earned)


@pytest.mark.parametrize("kernel", ["python", "compiled"])
def test_runs_in_two_processes_equal_runs_one_by_one(kernel):
    if kernel == "compiled":
        pytest.importorskip("numba")
    rewards = grid_rewards(6, 5, dusty=17)
    settings = Settings(episodes=300, epsilon=0.4, seed=5)
    reference = np.linspace(0, 1, rewards.n_moves)
    options = {"kernel": kernel, "reference": reference, "returns": True}
    alone = [train(rewards, settings, seed=child, **options) for child in spawned(5, 7)]
    pooled = list(train_each(rewards, settings, spawned(5, 7), 7, jobs=2, **options))
    assert len(pooled) == 7 and all(same(a, b) for a, b in zip(alone, pooled, strict=True))
    assert len({a.steps for a in alone}) > 1  # the seeds differ, so the order is checked too


def test_processes_are_used_only_when_it_pays(monkeypatch):
    monkeypatch.setattr(seeds, "cores", lambda: 2)
    assert workers_for(Settings(episodes=1000, max_steps=100), 1, 10_000) == 1  # one run
    assert workers_for(Settings(episodes=1000, max_steps=100), 8, 7) == 1  # short runs: seven rooms
    assert workers_for(Settings(episodes=1000, max_steps=100), 8, 10_000) == 2
    assert workers_for(Settings(episodes=1000, max_steps=100), 8, 10_000) == 2
    monkeypatch.setattr(seeds, "cores", lambda: 1)
    assert workers_for(Settings(episodes=100_000, max_steps=100), 8, 10_000) == 1


def test_stopping_early_stops_the_processes():
    rewards = grid_rewards(4, 4, dusty=5)
    runs = train_each(rewards, Settings(episodes=200), spawned(1, 1000), 1000, jobs=2, kernel="python")
    first = next(runs)
    runs.close()  # terminates the pool; nothing is left running
    assert same(first, train(rewards, Settings(episodes=200), seed=next(spawned(1, 1000)), kernel="python"))


@pytest.mark.parametrize("command", [["train", "--seeds", "5"], ["compare", "--seeds", "3", "--learners", "q,sarsa"]])
@pytest.mark.parametrize("json", [[], ["--json"]])
def test_the_commands_print_the_same_bytes_with_processes(runner, workdir, monkeypatch, command, json):
    from plans import grid

    from dusty_cli.cli import app

    (workdir / "grid.yaml").write_text(grid(5, 4, seed=2), encoding="utf-8")
    argv = [command[0], "grid.yaml", *command[1:], "--episodes", "400", "--epsilon", "0.5", *json]
    monkeypatch.setattr(seeds, "cores", lambda: 2)
    monkeypatch.setattr(seeds, "PARALLEL_MOVES", 10**18)
    one = runner.invoke(app, argv)
    monkeypatch.setattr(seeds, "PARALLEL_MOVES", 0)
    assert workers_for(Settings(episodes=400), 3, 20) == 2
    two = runner.invoke(app, argv)
    assert one.exit_code == two.exit_code == 0, one.output + two.output
    assert one.stdout == two.stdout and one.stdout
