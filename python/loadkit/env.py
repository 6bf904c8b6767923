"""KitchenEnv: one deterministic kitchen with the Gymnasium API.

    env = loadkit.KitchenEnv("fill-cup", observation="pixels", render_mode="rgb_array")
    obs, info = env.reset(seed=7)          # kitchen seed 7, as `loadkit record --seed 7`
    while True:
        a = env.action_space.sample(mask=info["action_mask"])
        obs, reward, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            break
    frame = env.render()                   # uint8 [300, 300, 3]
    snap = env.get_state()                 # bytes: the exact kitchen, RNG included
    env.set_state(snap)                    # back to that step; returns (obs, info)

Seeds: reset(seed=s) starts the kitchen from seed s; reset() continues the episode-seed
chain of the last seeded reset (SplitMix64, as traces restart episodes), so a sequence of
resets is a function of the first seed. The very first reset without a seed draws one
from np_random (entropy-seeded, as in Gymnasium).

The kitchen is a training run's by default: objects listed by their pixel bounding box
(visibility="pixel-box"; "rendered" lists by the pixel count) in the latest layout
(layout=2; 1 is the first, docs/kitchen.md "Layout").
"""

from __future__ import annotations

import operator
import warnings

import numpy as np

from . import _loadkit as _C
from . import spaces

OBSERVATIONS = ("pixels", "oracle", "both")
ENV_ID = "loadkit/Kitchen-v0"

_Base = spaces._gym.Env if spaces.GYMNASIUM else object


def observation_space(patch=32, observation="pixels"):
    """The Dict space of one observation (see docs/python.md "Spaces")."""
    n, pi = _C.MAX_VISIBLE, np.pi
    half = _C.ROOM_HALF
    s = {"ego": spaces.Box(0, 255, (_C.EGO_SIZE, _C.EGO_SIZE), np.uint8)}
    if observation in ("pixels", "both"):
        s["patches"] = spaces.Box(0, 255, (n, patch, patch), np.uint8)
    s["mask"] = spaces.MultiBinary(n)
    s["boxes"] = spaces.Box(0, _C.IMAGE_SIZE, (n, 4), np.int16)
    # x, y, z (m; y is the eye height), pitch, yaw, roll (radians)
    s["loc"] = spaces.Box(np.array([-half, 0.0, -half, -pi / 2, -2 * pi, -pi], np.float32),
                          np.array([half, 2.0, half, pi / 2, 2 * pi, pi], np.float32),
                          (_C.LOC_SIZE,), np.float32)
    if observation in ("oracle", "both"):
        # category (0 .. types - 1), flags 0/1, distance (m), temperature -1/0/+1
        s["oracle"] = spaces.Box(-1.0, float(_C.NUM_OBJECT_TYPES), (n, _C.ORACLE_FEATURES),
                                 np.float32)
    return spaces.Dict(s)


class EnvSpec:
    """Stand-in for gymnasium's EnvSpec: the constructor arguments, and make()."""

    def __init__(self, kwargs):
        self.id = ENV_ID
        self.entry_point = "loadkit.env:KitchenEnv"
        self.kwargs = dict(kwargs)
        self.nondeterministic = False
        self.max_episode_steps = None

    def make(self, **kwargs):
        return KitchenEnv(**{**self.kwargs, **kwargs})


def _make_spec(kwargs):
    if spaces.GYMNASIUM:
        from gymnasium.envs.registration import EnvSpec as GymSpec
        return GymSpec(id=ENV_ID, entry_point="loadkit.env:KitchenEnv", kwargs=dict(kwargs),
                       nondeterministic=False)
    return EnvSpec(kwargs)


class KitchenEnv(_Base):
    """A task kitchen: Discrete(168) actions, Dict observations (see the module doc)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, task, *, observation="pixels", patch=32, render_mode=None,
                 max_steps=500, visibility="pixel-box", layout=2):
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {OBSERVATIONS}, got {observation!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        pixels = observation in ("pixels", "both")
        oracle = observation in ("oracle", "both")
        self._core = _C.KitchenCore(task, int(patch), int(max_steps), pixels, oracle,
                                    str(visibility), int(layout))
        self.task = task
        self.observation_mode = observation
        self.render_mode = render_mode
        self.observation_space = observation_space(patch, observation)
        self.action_space = spaces.Discrete(_C.NUM_ACTIONS)
        self.visibility = visibility
        self.layout = int(layout)
        self.spec = _make_spec(dict(task=task, observation=observation, patch=patch,
                                    render_mode=render_mode, max_steps=max_steps,
                                    visibility=visibility, layout=layout))
        self._np_random = None
        self._np_random_seed = None

    # -- Gymnasium's seeding, also without gymnasium --
    @property
    def np_random(self):
        if self._np_random is None:
            self._np_random, self._np_random_seed = spaces.np_random()
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random = value

    @property
    def unwrapped(self):
        return self

    def reset(self, *, seed=None, options=None):
        if options is not None:
            if not isinstance(options, dict):
                raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
            unknown = sorted(set(options))
            if unknown:
                raise ValueError(f"unknown reset options {unknown} (KitchenEnv takes none)")
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
                raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
            if seed >= 2**64:
                raise ValueError(f"seed must be below 2**64, got {seed}")
            self._np_random, self._np_random_seed = spaces.np_random(int(seed))
            kitchen_seed = int(seed)
        elif not self._core.started:
            kitchen_seed = int(self.np_random.integers(0, 2**63))
        else:
            return self._core.reset_next()
        return self._core.reset(kitchen_seed)

    def step(self, action):
        try:
            a = operator.index(action)
        except TypeError:
            raise TypeError("action must be an integer in [0, %d), got %r of type %s"
                            % (_C.NUM_ACTIONS, action, type(action).__name__)) from None
        return self._core.step(a)

    def render(self):
        if self.render_mode is None:
            warnings.warn("KitchenEnv.render() without a render_mode: pass "
                          "render_mode='rgb_array' to the constructor", stacklevel=2)
            return None
        return self._core.render()

    def close(self):
        self._core.close()

    # -- exact branching --
    def get_state(self) -> bytes:
        """The whole kitchen (Data with its RNG) and the episode-seed chain, as bytes."""
        return self._core.get_state()

    def set_state(self, state: bytes):
        """Restores get_state() bytes of this build and task; returns (obs, info).

        Raises loadkit.StateError for bytes of another build, task or configuration."""
        if not isinstance(state, (bytes, bytearray, memoryview)):
            raise TypeError(f"state must be bytes, got {type(state).__name__}")
        self._core.set_state(bytes(state))
        return self._core.observation()

    @property
    def state_hash(self) -> int:
        """kitchen::hash of the current state (equal hashes step identically)."""
        return self._core.state_hash

    def __repr__(self):
        return f"KitchenEnv({self.task!r}, observation={self.observation_mode!r})"


def action_name(action: int) -> str:
    """'MoveAhead', ..., 'Pickup(3)' (interaction on visible object 3)."""
    return _C.action_name(int(action))
