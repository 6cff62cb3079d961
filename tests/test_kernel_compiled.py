"""The compiled kernel gives bit-identical tables and step counts to the Python kernel.

Runs wherever the `fast` extra (numba) is installed; CI installs it.
"""

import numpy as np
import pytest
from conftest import APARTMENTS, grid_rewards

from dusty_cli.errors import DustyError
from dusty_cli.learning import draws
from dusty_cli.learning.trainer import choose_kernel, train
from dusty_cli.model.apartment import load_apartment
from dusty_cli.model.settings import Settings

numba = pytest.importorskip("numba")

SETTINGS = [
    Settings(episodes=500),
    Settings(episodes=500, seed=9, epsilon=0.25),
    Settings(episodes=500, seed=2, epsilon=0.0, max_steps=7),
    Settings(episodes=2000, seed=3, epsilon_decay="exponential", epsilon_min=0.01, alpha_decay="linear", alpha_min=0.1),
    Settings(episodes=50_000, until_converged=True, check_every=50),
]


@pytest.mark.parametrize("settings", SETTINGS, ids=lambda s: f"eps{s.epsilon}-ep{s.episodes}")
@pytest.mark.parametrize("which", ["five_rooms", "seven_rooms", "grid"])
def test_compiled_equals_python_bit_for_bit(settings, which):
    rewards = (
        grid_rewards(12, 9, dusty=12 * 9 - 1)
        if which == "grid"
        else load_apartment(APARTMENTS / f"{which}.yaml").rewards
    )
    python = train(rewards, settings, kernel="python")
    compiled = train(rewards, settings, kernel="compiled")
    assert compiled.steps == python.steps and compiled.episodes == python.episodes
    assert np.array_equal(compiled.q, python.q)


@pytest.mark.parametrize("chunk", [5, 203, 1 << 18])
def test_compiled_results_do_not_depend_on_the_chunk_size(monkeypatch, chunk):
    rewards = grid_rewards(6, 6, dusty=35)
    reference = train(rewards, Settings(episodes=300, epsilon=0.5), kernel="python")
    monkeypatch.setattr(draws, "CHUNK", chunk)
    monkeypatch.setattr(draws, "ARRAY_CHUNK", chunk)
    monkeypatch.setattr(draws, "FIRST_CHUNK", min(chunk, draws.FIRST_CHUNK))
    result = train(rewards, Settings(episodes=300, epsilon=0.5), kernel="compiled")
    assert np.array_equal(result.q, reference.q) and result.steps == reference.steps


def test_auto_picks_the_compiled_kernel_only_for_big_jobs():
    assert choose_kernel("auto", Settings()) == "python"
    assert choose_kernel("auto", Settings(episodes=100_000)) == "compiled"
    assert choose_kernel("python", Settings(episodes=100_000)) == "python"
    with pytest.raises(DustyError, match="unknown kernel 'gpu'"):
        choose_kernel("gpu", Settings())


def test_the_compiled_kernel_is_the_loop_itself_compiled():
    from dusty_cli.learning import kernel_compiled, loop

    for learner in (loop.Q_LEARNING, loop.SARSA, loop.EXPECTED_SARSA, loop.DOUBLE_Q):
        for slippery in (False, True):
            assert kernel_compiled.compiled(learner, slippery).py_func is loop.loop_for(learner, slippery)


LEARNER_SETTINGS = [
    Settings(episodes=400, seed=4, epsilon=0.3),
    Settings(episodes=400, seed=6, epsilon_decay="linear", epsilon_min=0.0, alpha_decay="exponential", alpha_min=0.1),
    Settings(episodes=20_000, seed=1, until_converged=True, check_every=40, epsilon=0.5),
]


@pytest.mark.parametrize("slip", [None, 0.25, "per-room"])
@pytest.mark.parametrize("settings", LEARNER_SETTINGS, ids=["eps0.3", "decays", "until-converged"])
@pytest.mark.parametrize("learner", ["q", "sarsa", "expected-sarsa", "double-q"])
def test_compiled_equals_python_bit_for_bit_for_every_learner_and_slip(learner, settings, slip):
    rewards = grid_rewards(5, 4, dusty=13)
    if slip == "per-room":
        slip = tuple(0.4 if room % 3 == 0 else 0.0 for room in range(rewards.n_rooms))
    settings = Settings(**{**settings.as_dict(), "learner": learner})
    python = train(rewards, settings, slip=slip, kernel="python", returns=True)
    compiled = train(rewards, settings, slip=slip, kernel="compiled", returns=True)
    assert compiled.steps == python.steps and compiled.episodes == python.episodes
    assert compiled.earned == python.earned > 0
    assert np.array_equal(compiled.q, python.q)


def test_several_seeds_are_bit_identical_between_kernels_for_every_learner():
    from dusty_cli.run import spawned

    rewards = grid_rewards(4, 4, dusty=5)
    for learner in ("q", "sarsa", "expected-sarsa", "double-q"):
        settings = Settings(episodes=300, epsilon=0.2, learner=learner)
        for child in spawned(3, 3):
            python = train(rewards, settings, seed=child, slip=0.1, kernel="python")
            compiled = train(rewards, settings, seed=child, slip=0.1, kernel="compiled")
            assert np.array_equal(python.q, compiled.q) and python.steps == compiled.steps


@pytest.mark.parametrize("chunk", [7, 4096])
def test_draws_made_ahead_on_a_thread_change_nothing(monkeypatch, chunk):
    import threading

    from dusty_cli.learning import trainer

    rewards = grid_rewards(6, 6, dusty=20)
    settings = Settings(episodes=3000, epsilon=0.3, seed=4)
    reference = train(rewards, settings, kernel="python")
    monkeypatch.setattr(trainer, "PREFETCH_DRAWS", 0)
    monkeypatch.setattr(trainer, "prefetch_pays", lambda: True)
    monkeypatch.setattr(draws, "ARRAY_CHUNK", chunk)
    made = []
    real = draws.Draws.prefetch

    def counted(self):
        made.append(True)
        return real(self)

    monkeypatch.setattr(draws.Draws, "prefetch", counted)
    result = train(rewards, settings, kernel="compiled")
    assert made and np.array_equal(result.q, reference.q) and result.steps == reference.steps
    assert not any(thread.name.startswith("dusty-draws") for thread in threading.enumerate())  # closed
