"""Trained LOAD agents (and the baselines) from run checkpoints.

    policy = loadkit.Policy.load("runs/fill-cup-load-1/checkpoint.bin")
    env = policy.make_env()                  # the kitchen it was trained in
    obs, info = env.reset(seed=3)
    a = policy.act(obs, info)                # greedy; policy.act(obs, epsilon=0.1)
    q = policy.q_values(obs)                 # float32 [168], -inf on absent objects

The network reads exactly the arrays KitchenEnv hands out (ego, loc, mask, and patches or
oracle features, as the agent was trained), so policy.act over KitchenEnv plays the
actions of `loadkit record --policy CHECKPOINT --epsilon 0` step for step.
"""

from __future__ import annotations

import numpy as np

from . import _loadkit as _C
from .env import KitchenEnv

_DTYPES = {"ego": np.uint8, "loc": np.float32, "mask": np.int8, "patches": np.uint8,
           "oracle": np.float32}


def _core_property(name, doc):
    return property(lambda self: getattr(self._core, name), doc=doc)


class Policy:
    def __init__(self, core, epsilon):
        self._core = core
        self.epsilon = float(epsilon)

    @classmethod
    def load(cls, path, *, epsilon: float = 0.0, seed: int = 0) -> "Policy":
        """Loads runs/NAME/checkpoint.bin. epsilon: default exploration of act();
        seed: the stream of its epsilon draws."""
        return cls(_C.Policy(str(path), int(seed)), epsilon)

    # what the checkpoint says, read from the C++ policy
    task = _core_property("task", "The task it was trained on.")
    agent = _core_property("agent", "The agent slug (load, aodqn, oracle, ...).")
    preset = _core_property("preset", "The network preset.")
    patch = _core_property("patch", "The object patch side it reads (32 or 64).")
    visibility = _core_property(
        "visibility", 'How its kitchen lists objects ("pixel-box" or "rendered").')
    layout = _core_property("layout", "The layout of the kitchen it was trained in.")

    @property
    def observation(self) -> str:
        """The KitchenEnv observation mode this policy reads."""
        return "pixels" if self._core.uses_pixels else "oracle"

    def make_env(self, **kwargs) -> KitchenEnv:
        """A KitchenEnv of the kitchen it was trained in (task, patch, visibility, layout)."""
        return KitchenEnv(self.task, observation=self.observation, patch=self.patch,
                          visibility=self.visibility, layout=self.layout, **kwargs)

    def check_env(self, env) -> None:
        """ValueError unless env is a kitchen this policy was trained in: an agent acting in
        another listing or layout would act on object indices it never learned."""
        got = (env.task, env.visibility, env.layout)
        want = (self.task, self.visibility, self.layout)
        if got != want:
            raise ValueError(f"the env is {got} (task, visibility, layout); this policy was "
                             f"trained in {want}: use policy.make_env()")

    def _arrays(self, obs):
        if not isinstance(obs, dict):
            raise TypeError(f"obs must be the dict KitchenEnv returns, got {type(obs).__name__}")
        need = ["ego", "loc", "mask", "patches" if self._core.uses_pixels else "oracle"]
        out = {}
        for k in need:
            if k not in obs:
                raise ValueError(f"obs has no '{k}': make the env with "
                                 f"observation='{self.observation}' (policy.make_env())")
            a = obs[k]
            if not isinstance(a, np.ndarray) or a.dtype != _DTYPES[k]:
                raise TypeError(f"obs['{k}'] must be a numpy array of dtype "
                                f"{np.dtype(_DTYPES[k])}, got "
                                f"{getattr(a, 'dtype', type(a).__name__)}")
            out[k] = np.ascontiguousarray(a)
        return (out["ego"], out["loc"], out["mask"], out.get("patches"), out.get("oracle"))

    def act(self, obs, info=None, *, epsilon=None) -> int:
        """An epsilon-greedy action index (greedy: the masked argmax of the Q values)."""
        eps = self.epsilon if epsilon is None else float(epsilon)
        return int(self._core.act(*self._arrays(obs), eps))

    def q_values(self, obs) -> np.ndarray:
        return self._core.q_values(*self._arrays(obs))

    def __repr__(self):
        return f"Policy({self.agent!r} on {self.task!r}, preset {self.preset!r})"
