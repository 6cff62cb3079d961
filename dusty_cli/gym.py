"""An apartment as a Gymnasium environment (the ``gym`` extra): ``dusty/Apartment-v0``.

Any agent written for Gymnasium can learn an apartment's routes, and ``dusty_cli.solve``
gives the exact values to check it against. Importing this module registers the
environment, so ``gymnasium.make("dusty_cli.gym:dusty/Apartment-v0", apartment=PATH)`` works.
"""

from __future__ import annotations

from copy import deepcopy
from dataclasses import replace
from pathlib import Path
from typing import Any, SupportsFloat

import numpy as np
from numpy.typing import NDArray

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.envs.registration import EnvSpec, WrapperSpec
    from gymnasium.wrappers import TimeLimit
except ModuleNotFoundError as missing:  # pragma: no cover - exercised without the extra only
    raise ModuleNotFoundError(
        "dusty_cli.gym needs Gymnasium; install it with: pip install 'dusty[gym]'", name=missing.name
    ) from None

from dusty_cli import run
from dusty_cli.errors import UsageError
from dusty_cli.learning.solver import slip_per_room
from dusty_cli.model.apartment import Apartment
from dusty_cli.model.settings import DEFAULTS
from dusty_cli.model.tour import task_of, with_clean
from dusty_cli.names import listing, plural, room_index

ENV_ID = "dusty/Apartment-v0"

NO_DOOR_REWARD = -1.0
"""The reward of a move into a room with no door from here (the article's -1 in R); the robot stays."""

Transition = tuple[float, int, float, bool]
"""(probability, next room, reward, terminated), as toy-text environments list them in ``P``."""
Outcome = tuple[int, float, bool]
"""(next room, reward, terminated): what one move makes."""


class ApartmentEnv(gymnasium.Env[np.int64, np.int64]):
    """
    The Dusty3000 robot in an apartment: it moves through doors until it finds a dusty room.

    ## Description
    The apartment file's rooms are the states and the rooms to move into are the actions,
    as in the article's reward matrix R. The robot moves through a door into a neighbouring
    room; a move into a room with no door from here leaves it where it is. With ``stay: true``
    in the file, the robot may also "move" into the dusty room it is in. The table a tabular
    agent learns here is the one ``dusty train`` learns, and ``dusty_cli.solve`` gives it exactly.

    On a slippery floor (the file's ``slip``, p in a room) the robot slips as in
    ``dusty_cli.learning.trainer``: with probability p the move made is a uniformly random one of the
    room's moves (possibly the chosen one) instead of the chosen one, a move into a room with no
    door included; the reward and the room are those of the move made. One transition model holds
    that rule: ``P`` lists its outcomes with their probabilities, and a step draws from it with
    ``self.np_random`` (the chance p first, then the move a slip makes).

    ## Action Space
    ``Discrete(n_rooms)``: the index (in the file's order) of the room to move into.
    ``info["action_mask"]`` (int8, one per room, a new array at every step) is 1 for the
    rooms with a door from the robot's room, so ``action_space.sample(info["action_mask"])``
    draws only moves that exist.

    ## Observation Space
    ``Discrete(n_rooms)``: the index of the room the robot is in. ``info["room"]`` names it.

    ## Rewards
    The rewards of R: 1 for a move into a dusty room, 0 for a move into a clean room,
    -1 for a move into a room with no door from here (and the robot stays).

    ## Starting State
    A uniformly random room (from ``self.np_random``), the way each episode of ``dusty train``
    starts; ``reset(options={"start": room})`` starts in ``room``, a name (matched as loosely
    as on the command line) or an index.

    ## Cleaning every room: ``clean: all``
    With ``clean: all`` (the file's, or ``clean="all"``) a state is the robot's room and the dusty
    rooms still dirty (``dusty_cli.model.tour``): the observation is ``Discrete(rooms · 2^k)`` for k
    dusty rooms, state ``room + rooms · cleaned`` (bit i of ``cleaned``: the i-th dusty room in room
    order, the robot's own room counted), so a reset gives the start room's index. Actions are
    rooms as above; ``info["dirty"]`` names the dusty rooms still dirty. Entering a dirty dusty
    room cleans it; only the move that cleans the last one earns 1 and ends the episode. A start in
    the only dusty room is clean at once: its first step ends the episode, earning 0.

    ## Episode End
    Terminated after a move that earns 1 (the robot found dust, or with ``clean: all`` cleaned the last room). Truncated after
    ``max_episode_steps`` moves (Gymnasium's ``TimeLimit``, given to ``gymnasium.make``),
    by default the apartment's ``max_steps`` (its training section, else 100); ``make``'s
    ``max_episode_steps=-1`` gets that default too. An environment built directly
    (``ApartmentEnv(...)``) has no time limit; its ``max_steps`` says the default. A step after
    the episode ended warns once, as Gymnasium's own environments do: call ``reset()``.

    ## Arguments
    ```python
    import gymnasium
    import dusty_cli.gym

    env = gymnasium.make("dusty/Apartment-v0", apartment="apartments/seven_rooms.yaml")
    ```
    * ``apartment``: the path of an apartment file, or an ``Apartment`` from ``dusty_cli.load``.
    * ``clean``: ``"first"`` or ``"all"``, instead of the file's ``clean`` (None: the file's).
    * ``render_mode``: ``"ansi"`` (text), ``"rgb_array"`` (the pixels of the PNG drawing of
      ``dusty draw --exact``, the robot's room filled amber; needs matplotlib, which the
      ``gym`` extra installs), or None.
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}  # noqa: RUF012 (gymnasium.Env declares metadata as a plain dict attribute)

    def __init__(
        self, apartment: Apartment | str | Path, render_mode: str | None = None, clean: str | None = None
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UsageError(f"unknown render mode '{render_mode}'; use one of 'ansi', 'rgb_array' or None")
        self.apartment = with_clean(run.apartment_of(apartment), clean)
        self.rooms = self.apartment.rooms
        self.max_steps = run.settings_for(self.apartment).max_steps
        """The episode length ``gymnasium.make`` gives by default: the apartment's ``max_steps``."""
        self.tour = self.apartment.tour if self.apartment.clean == "all" else None
        """With ``clean: all``, the states' graph (``model.tour.Tour``); None: the states are the rooms."""
        task = task_of(self.apartment)  # the model, compiled once: each state's moves, their targets and rewards
        self._indptr: NDArray[np.int64] = task.rewards.indptr
        self._target: NDArray[np.int64] = task.rewards.target
        self._into: NDArray[np.int64] = self._target % len(self.rooms)
        """The room each move goes into (its target's room), in room order per state."""
        self._reward: NDArray[np.float64] = task.rewards.reward
        self._states = task.rewards.n_rooms
        slips = slip_per_room(task.slip, self._states)
        self._slip = np.asarray(slips, dtype=np.float64) if slips else np.zeros(self._states)
        self._dusty = np.zeros(len(self.rooms), dtype=bool)
        self._dusty[list(self.apartment.dusty)] = True
        self.observation_space = spaces.Discrete(self._states)
        self.action_space = spaces.Discrete(len(self.rooms))
        self.render_mode = render_mode
        self._room: int | None = None
        self._last: tuple[int, float] | None = None
        self._steps = 0
        self._ended = self._warned = False  # the episode has ended; a step after it has been warned about
        self._transitions: dict[int, dict[int, list[Transition]]] | None = None
        self._scene: Any = None
        self._frames: dict[int, NDArray[np.uint8]] = {}

    # ------------------------------------------------------------------
    # The dynamics

    def _move(self, room: int, action: int) -> Outcome:
        """Where ``action`` from ``room`` leads, what it earns, and whether that ends the episode."""
        lo, hi = int(self._indptr[room]), int(self._indptr[room + 1])
        if lo == hi and self.tour is not None and self.tour.cleaned_of(room) == self.tour.full:
            return room, 0.0, True  # clean at once (the only dusty room was the start)
        slot = lo + int(np.searchsorted(self._into[lo:hi], action))
        if slot == hi or int(self._into[slot]) != action:
            return room, NO_DOOR_REWARD, False
        return self._made(slot)

    def _made(self, slot: int) -> Outcome:
        reward = float(self._reward[slot])
        return int(self._target[slot]), reward, reward >= 1.0

    def _model(self, room: int, action: int) -> tuple[Outcome, float, list[Outcome]]:
        """The transition model of ``action`` in ``room``, the one home of the slip rule: the chosen move's
        outcome, the probability p that the floor slips, and the outcomes a slip picks from uniformly
        (every move of the room, the chosen one included). ``P`` lists it; ``step`` draws from it."""
        p = float(self._slip[room])
        lo, hi = int(self._indptr[room]), int(self._indptr[room + 1])
        return self._move(room, action), p, [self._made(slot) for slot in range(lo, hi)] if p > 0.0 else []

    def _check_index(self, value: object, what: str) -> int:
        """``value`` as a room's (a state's) index, or the one error of a room or an action out of range."""
        count = self._states if what == "room" else len(self.rooms)
        if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and 0 <= value < count:
            return int(value)
        shown = int(value) if isinstance(value, np.integer) else value
        kind = "state" if self.tour is not None and what == "room" else "room"
        raise UsageError(f"the {what} must be a {kind} index from 0 to {count - 1}, not {shown!r}")

    def action_mask(self, room: int) -> NDArray[np.int8]:
        """1 for each room a door leads into from ``room`` (its own index too with ``stay`` in a dusty room);
        with ``clean: all``, ``room`` is a state (all zeros once everything is clean)."""
        room = self._check_index(room, "room")
        mask = np.zeros(len(self.rooms), dtype=np.int8)
        mask[self._into[self._indptr[room] : self._indptr[room + 1]]] = 1
        return mask

    def outcomes(self, room: int, action: int) -> list[Transition]:
        """Every outcome of ``action`` in ``room`` with its probability: the chosen move first, then the
        other moves a slippery floor may make instead, in room order."""
        return self._outcomes(self._check_index(room, "room"), self._check_index(action, "action"))

    def _outcomes(self, room: int, action: int) -> list[Transition]:
        chosen, p, moves = self._model(room, action)
        if not moves:
            return [(1.0, *chosen)]
        found = {chosen: 1.0 - p}
        for made in moves:
            found[made] = found.get(made, 0.0) + p / len(moves)
        return [(probability, *made) for made, probability in found.items()]

    @property
    def P(self) -> dict[int, dict[int, list[Transition]]]:
        """``P[room][action] = [(probability, next room, reward, terminated), ...]`` for planners: one
        outcome of probability 1.0 on a floor that does not slip. Built once, on first use.

        It holds states x rooms entries: for a big apartment, read ``dusty_cli.solve`` instead.
        """
        if self._transitions is None:
            n = len(self.rooms)
            self._transitions = {
                room: {action: self._outcomes(room, action) for action in range(n)} for room in range(self._states)
            }
        return self._transitions

    def check_reset(self, seed: object = None, options: object = None) -> int | None:
        """The start room ``reset`` would take from ``options`` (None: a random one), or the error it would raise.

        ``reset`` calls it before anything changes, and so does ``gymnasium.make``'s time limit before
        Gymnasium's own checks see the call: a reset that raises leaves the environment as it was.
        """
        if seed is not None and not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
            raise UsageError(f"reset's seed must be a whole number of at least 0, or None, not {seed!r}")
        if options is None:
            return None
        if not isinstance(options, dict):
            raise UsageError(f"reset's options must be a dict such as {{'start': 'kitchen'}}, not {options!r}")
        unknown = sorted(str(key) for key in set(options) - {"start"})
        if unknown:
            raise UsageError(f"unknown reset option '{unknown[0]}'; the only option is 'start' (a room)")
        start = options.get("start")
        return None if start is None else self._start_room(start)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.int64, dict[str, Any]]:
        start = self.check_reset(seed, options)
        super().reset(seed=seed)
        self._room = int(self.np_random.integers(len(self.rooms))) if start is None else start
        self._last, self._steps, self._ended, self._warned = None, 0, False, False
        return np.int64(self._room), self._info()

    def _start_room(self, start: object) -> int:
        if isinstance(start, str):
            return room_index(self.rooms, start)
        if isinstance(start, (int, np.integer)) and not isinstance(start, bool) and 0 <= start < len(self.rooms):
            return int(start)
        raise UsageError(
            f"the start room must be a room's name or an index from 0 to {len(self.rooms) - 1}, not {start!r}"
        )

    def step(self, action: int | np.integer[Any]) -> tuple[np.int64, SupportsFloat, bool, bool, dict[str, Any]]:
        if self._room is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        move = self._check_index(action, "action")
        if self._ended:
            self._warned = warn_after_end("terminated", self._warned)
        chosen, p, moves = self._model(self._room, move)
        slipped = p > 0.0 and self.np_random.random() < p and moves  # the floor slips: a move of the room instead
        room, reward, terminated = moves[int(self.np_random.integers(len(moves)))] if slipped else chosen
        self._last = (self._room, reward)
        self._room, self._steps, self._ended = room, self._steps + 1, self._ended or terminated
        # truncated is False: the time limit is the TimeLimit wrapper's, added by gymnasium.make
        return np.int64(room), reward, terminated, False, self._info()

    def _info(self) -> dict[str, Any]:
        assert self._room is not None
        info = {"action_mask": self.action_mask(self._room), "room": self.rooms[self._room % len(self.rooms)]}
        if self.tour is not None:
            info["dirty"] = [self.rooms[d] for d in self.tour.dirty(self._room)]
        return info

    # ------------------------------------------------------------------
    # Rendering

    def render(self) -> str | NDArray[np.uint8] | None:  # the type of the render mode's frames
        if self.render_mode is None:
            gymnasium.logger.warn(
                "render() was called without a render mode; create the environment with "
                'render_mode="ansi" or "rgb_array"'
            )
            return None
        if self._room is None:
            raise gymnasium.error.ResetNeeded("call reset() before render()")
        if self.render_mode == "ansi":
            return _text(self)
        return _pixels(self)

    def close(self) -> None:
        self._frames.clear()


def _text(env: ApartmentEnv) -> str:
    """The ansi frame: where the robot is, its last move, its doors, the dust (or what is still dirty)."""
    assert env._room is not None
    rooms, state = env.rooms, env._room
    room = state % len(rooms)
    where = f"{rooms[room]} (dusty)" if env._dusty[room] else rooms[room]
    moves = plural(env._steps, "move")
    lines = [f"{env.apartment.name}: the robot is in the {where}, after {moves}"]
    if env._last is not None:
        before, reward = env._last
        moved = "stayed (no door there)" if reward == NO_DOOR_REWARD else f"came from the {rooms[before % len(rooms)]}"
        lines.append(f"last move: {moved}, reward {reward:g}")
    doors = [rooms[i] for i in np.flatnonzero(env.action_mask(state))] if env.tour is None else []
    if env.tour is not None:  # every door of the room, also once everything is clean
        doors = [rooms[i] for i in env.apartment.rewards.target[env.apartment.rewards.moves(room)].tolist()]
    lines.append(f"doors to: {_listing(doors)}")
    dirty = env.apartment.dusty if env.tour is None else env.tour.dirty(state)
    lines.append(f"{'dust in' if env.tour is None else 'still dirty'}: {_listing([rooms[i] for i in dirty])}")
    return "\n".join(lines) + "\n"


def _pixels(env: ApartmentEnv) -> NDArray[np.uint8]:
    """The rgb_array frame of the robot's room, painted once per room and kept (see ``FRAMES_KEPT``)."""
    assert env._room is not None
    if env._scene is None:
        env._scene = _drawing(env.apartment)
    room = env._room % len(env.rooms)
    frame = env._frames.get(room)
    if frame is None:
        frame = _frame(env._scene, room)
        while env._frames and (len(env._frames) + 1) * frame.nbytes > FRAMES_KEPT:
            env._frames.pop(next(iter(env._frames)))  # the oldest first
        env._frames[room] = frame
    return frame.copy()


def _listing(names: list[str], limit: int = 6) -> str:
    return listing(names, limit) if names else "none"


# ----------------------------------------------------------------------------
# rgb_array: the drawing of ``dusty draw`` (the png extra), the robot's room filled

ROBOT = "#ffb300"
"""The fill of the robot's room in an rgb_array frame (the other rooms keep their shade of value)."""
FRAMES_KEPT = 64 * 2**20
"""rgb_array frames are kept, per room, up to this many bytes: painting one takes a tenth of a second or more."""


def _drawing(apartment: Apartment) -> Any:
    """The drawing of ``apartment`` with its exact values and best moves, as ``dusty draw --exact`` makes it."""
    from dusty_cli.run.scene import build_scene

    return build_scene(apartment, run.solve(apartment).policy, "the exact solution")


def _frame(scene: Any, room: int) -> NDArray[np.uint8]:
    """The pixels of ``scene`` with ``room`` filled in the robot's colour and noted as the robot's."""
    from dusty_cli.drawing import png

    try:
        png.require()
    except png.MissingExtra:
        raise gymnasium.error.DependencyNotInstalled(
            "rgb_array frames are the PNG drawing, which needs matplotlib; install it with pip install 'dusty[gym]'"
        ) from None
    rooms = tuple(
        replace(drawn, fill=ROBOT, note=f"robot · {drawn.note}" if drawn.note else "") if drawn.index == room else drawn
        for drawn in scene.rooms
    )
    pixels: NDArray[np.uint8] = png.render_rgb(replace(scene, rooms=rooms))
    return pixels


# ----------------------------------------------------------------------------
# Registration


DEFAULT_TIME_LIMIT = WrapperSpec("DefaultTimeLimit", "dusty_cli.gym:default_time_limit", {})
"""The wrapper ``gymnasium.make`` adds to every ``dusty/Apartment-v0``: ``default_time_limit``."""


def warn_after_end(how: str, warned: bool) -> bool:
    """Warn, once an episode, of a step after it ended, as Gymnasium's own environments do; True: warned."""
    if not warned:
        gymnasium.logger.warn(
            f"You are calling 'step()' even though this environment has already returned {how} = True. "
            f"You should always call 'reset()' once you receive '{how} = True' -- any further steps are "
            "undefined behavior."
        )
    return True


class ApartmentTimeLimit(TimeLimit[Any, Any]):
    """Gymnasium's ``TimeLimit``, which also checks ``reset``'s arguments before the wrappers inside it see
    them (so that a reset that raises leaves the environment usable) and warns of a step after truncation."""

    def __init__(self, env: gymnasium.Env[Any, Any], max_episode_steps: int) -> None:
        super().__init__(env, max_episode_steps)
        self.truncated = self.warned = False

    @property  # gymnasium.Env declares spec an attribute, its wrappers (TimeLimit too) a property
    def spec(self) -> EnvSpec | None:  # type: ignore[override]
        """``TimeLimit``'s spec, which names this wrapper too, so that ``gymnasium.make(env.spec)`` makes it again."""
        spec = super().spec
        if spec is None or DEFAULT_TIME_LIMIT in spec.additional_wrappers:
            return spec
        spec = deepcopy(spec)
        spec.additional_wrappers += (DEFAULT_TIME_LIMIT,)
        return spec

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        if isinstance(self.unwrapped, ApartmentEnv):
            self.unwrapped.check_reset(seed, options)
        self.truncated = self.warned = False
        return super().reset(seed=seed, options=options)

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        if self.truncated:
            self.warned = warn_after_end("truncated", self.warned)
        observation, reward, terminated, truncated, info = super().step(action)
        self.truncated = self.truncated or (truncated and not terminated)
        return observation, reward, terminated, truncated, info


def default_time_limit(env: gymnasium.Env[Any, Any]) -> gymnasium.Env[Any, Any]:
    """The time limit of ``gymnasium.make``: the apartment's ``max_steps``, unless ``make`` was given
    ``max_episode_steps`` (then that), as an ``ApartmentTimeLimit``."""
    if isinstance(env, TimeLimit):
        spec = env.spec
        if spec is None or spec.max_episode_steps is None:  # pragma: no cover - make always gives a TimeLimit its spec
            return env
        return ApartmentTimeLimit(env.env, spec.max_episode_steps)
    inner: Any = env
    while isinstance(inner, gymnasium.Wrapper):
        if isinstance(inner, TimeLimit):
            return env
        inner = inner.env
    steps = env.unwrapped.max_steps if isinstance(env.unwrapped, ApartmentEnv) else DEFAULTS.max_steps
    return ApartmentTimeLimit(env, steps)


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="dusty_cli.gym:ApartmentEnv", additional_wrappers=(DEFAULT_TIME_LIMIT,))

__all__ = [
    "ENV_ID",
    "NO_DOOR_REWARD",
    "ApartmentEnv",
    "ApartmentTimeLimit",
    "Outcome",
    "Transition",
    "default_time_limit",
]
