"""Training memory is bounded by the apartment, never by a setting (measured as peak RSS in a subprocess).

Each case runs in a fresh interpreter on a tiny apartment, so that a huge count ends in moments: dust is
one move away (``max_steps`` of 10**8 ends every episode after one move), or the run is interrupted after
a number of draw fetches, as Ctrl-C would, which must come out of ``train`` as KeyboardInterrupt.
"""

import itertools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from plans import rewards_from_matrix

from dusty_cli.learning import trainer
from dusty_cli.learning.trainer import train
from dusty_cli.model.settings import Settings

ROOT = Path(__file__).resolve().parent.parent

CHILD = """
import json, sys
sys.path.insert(0, {root!r})
from dusty_cli.learning import draws, trainer
from dusty_cli.model.rewards import Rewards
from dusty_cli.model.settings import Settings

def peak_mib():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024

kernel, stop_after, settings = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3])
rewards = Rewards.from_edges(3, [0, 0, 1, 2], [1, 2, 0, 0], [1, 0, 1, 0])  # 0 <-> 1 earns 1, 0 <-> 2 nothing
trainer.train(rewards, Settings(episodes=50), kernel=kernel)  # imports and (for numba) loads the kernel
before = peak_mib()
fetches = 0
for name in ("ensure", "array"):
    real = getattr(draws.Draws, name)
    def counted(self, needed, *wanted, _real=real):
        global fetches
        fetches += 1
        if fetches == stop_after:
            raise KeyboardInterrupt
        return _real(self, needed, *wanted)
    setattr(draws.Draws, name, counted)
try:
    result = trainer.train(rewards, Settings(**settings), kernel=kernel)
    outcome = {{"episodes": result.episodes, "steps": result.steps, "curve": len(result.curve)}}
except KeyboardInterrupt:
    outcome = {{"interrupted": True}}
outcome["grew_mib"] = peak_mib() - before
outcome["fetches"] = fetches
print(json.dumps(outcome))
"""

KERNELS = [
    "python",
    pytest.param(
        "compiled",
        marks=pytest.mark.skipif(
            not trainer.compiled_available(), reason="the compiled kernel needs numba (the fast extra)"
        ),
    ),
]


def run_child(kernel: str, settings: dict, stop_after: int = 0) -> dict:
    if not Path("/proc/self/status").exists():
        pytest.skip("peak RSS is read from /proc/self/status (Linux)")
    script = CHILD.format(root=str(ROOT))
    done = subprocess.run(
        [sys.executable, "-c", script, kernel, str(stop_after), json.dumps(settings)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.parametrize("kernel", KERNELS)
def test_a_huge_max_steps_fetches_draws_as_the_episode_goes(kernel):
    # Before: the draws of a whole episode were fetched up front, 2 * 10**8 of them (gigabytes).
    outcome = run_child(kernel, {"episodes": 3, "max_steps": 10**8, "epsilon": 0.5})
    assert outcome["episodes"] == 3 and outcome["grew_mib"] < 16


@pytest.mark.parametrize("kernel", KERNELS)
def test_huge_episode_counts_run_in_constant_memory_and_stop_at_ctrl_c(kernel):
    # Before: alpha and epsilon were listed for every episode of a check window (here 10**10 of them).
    outcome = run_child(kernel, {"episodes": 10**10, "alpha_decay": "linear"}, stop_after=60)
    assert outcome == {"interrupted": True, "grew_mib": outcome["grew_mib"], "fetches": 60}
    assert outcome["grew_mib"] < 16


def test_a_long_learning_curve_is_thinned_not_grown(monkeypatch):
    rewards = rewards_from_matrix([[-1, 1, 0], [1, -1, -1], [0, -1, -1]])
    reference = np.array([1.0, 0.95, 0.95, 0.95])[: rewards.n_moves]
    settings = Settings(episodes=100, check_every=1)
    full = train(rewards, settings, reference=reference).curve
    assert len(full) == 100
    monkeypatch.setattr(trainer, "MAX_CURVE_POINTS", 8)
    thinned = train(rewards, settings, reference=reference).curve
    assert len(thinned) <= 9 and thinned[0] == full[0] and thinned[-1] == full[-1]
    assert set(thinned) <= set(full)
    strides = {b[0] - a[0] for a, b in itertools.pairwise(thinned[:-1])}  # the last stride may be shorter
    assert strides == {16}
