"""VectorKitchenEnv: N kitchens stepped together in C++, the GIL released.

    envs = loadkit.VectorKitchenEnv(16, "fill-cup", seed=0, threads=2)
    obs, info = envs.reset()                  # env i starts from kitchen seed 0 + i
    actions = np.zeros(16, np.int64)
    obs, rewards, terminated, truncated, info = envs.step(actions)   # obs["ego"]: [16, 84, 84]

Autoreset: Gymnasium 1.0's default next-step mode. The step on which env i's episode ends
reports it; the following step() ignores env i's action, resets it with the next seed of
its chain and returns that first observation with reward 0, terminated and truncated
False, and info["autoreset"][i] True. Env i's bits equal those of KitchenEnv with
reset(seed=seed + i), the same actions, and reset() after each episode, for any `threads`.
"""

from __future__ import annotations

import os

import numpy as np

from . import _loadkit as _C
from . import spaces
from .env import OBSERVATIONS, observation_space

AUTORESET_MODE = "NextStep"

if spaces.GYMNASIUM:
    import gymnasium.vector as _gv
    _Base = _gv.VectorEnv
else:
    _Base = object


def _batch_space(space, n):
    """Gymnasium's batch_space for the spaces used here."""
    if isinstance(space, spaces.Dict):
        return spaces.Dict({k: _batch_space(s, n) for k, s in space.items()})
    if isinstance(space, spaces.Box):
        return spaces.Box(np.broadcast_to(space.low, (n,) + space.shape).copy(),
                          np.broadcast_to(space.high, (n,) + space.shape).copy(),
                          (n,) + space.shape, space.dtype)
    if isinstance(space, spaces.MultiBinary):
        return spaces.MultiBinary((n,) + tuple(space.shape))
    if isinstance(space, spaces.Discrete):
        return spaces.MultiDiscrete(np.full(n, int(space.n), np.int64))
    raise TypeError(f"cannot batch {space}")


class VectorKitchenEnv(_Base):
    metadata = {"render_modes": [], "autoreset_mode": AUTORESET_MODE}
    if spaces.GYMNASIUM and hasattr(_gv, "AutoresetMode"):
        metadata["autoreset_mode"] = _gv.AutoresetMode.NEXT_STEP

    def __init__(self, num_envs, task, *, seed=0, threads=None, observation="pixels", patch=32,
                 max_steps=500, visibility="pixel-box", layout=2):
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {OBSERVATIONS}, got {observation!r}")
        if threads is None:
            threads = min(int(num_envs), os.cpu_count() or 1)
        pixels = observation in ("pixels", "both")
        oracle = observation in ("oracle", "both")
        self._core = _C.VectorKitchenCore(int(num_envs), task, int(patch), int(max_steps), pixels,
                                          oracle, str(visibility), int(layout), int(threads))
        self.visibility = visibility
        self.layout = int(layout)
        self.num_envs = int(num_envs)
        self.task = task
        self.seed = int(seed)
        self.render_mode = None
        self.single_observation_space = observation_space(patch, observation)
        self.single_action_space = spaces.Discrete(_C.NUM_ACTIONS)
        self.observation_space = _batch_space(self.single_observation_space, self.num_envs)
        self.action_space = _batch_space(self.single_action_space, self.num_envs)
        self.closed = False

    @property
    def threads(self) -> int:
        return self._core.threads

    def reset(self, *, seed=None, options=None):
        """seed: env i starts from seed + i; None: the constructor's seed on the first reset,
        later each env's next chain seed."""
        if options:
            raise ValueError(f"unknown reset options {sorted(options)} (VectorKitchenEnv takes none)")
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
                raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
            return self._core.reset(int(seed))
        if not self._core.started:
            return self._core.reset(self.seed)
        return self._core.reset_next()

    def step(self, actions):
        a = np.asarray(actions)
        if not np.issubdtype(a.dtype, np.integer):
            raise TypeError(f"actions must be integers, got dtype {a.dtype}")
        return self._core.step(a.astype(np.int64, copy=False))

    def close(self, **kwargs):
        if not self.closed:
            self._core.close()
            self.closed = True

    def __del__(self):
        if hasattr(self, "_core"):
            self.close()

    def __repr__(self):
        return f"VectorKitchenEnv({self.num_envs}, {self.task!r}, threads={self.threads})"
