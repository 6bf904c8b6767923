"""Observation and action spaces: Gymnasium's when it is importable, stand-ins otherwise.

    from loadkit.spaces import Box, Discrete, Dict, MultiBinary, MultiDiscrete
    space = Box(0, 255, (84, 84), np.uint8)
    space.seed(1); x = space.sample(); assert x in space

The stand-ins have the attributes and methods agents use (shape, dtype, low/high, n,
contains / `in`, seed, seeded sample with an optional int8 mask for Discrete) with
Gymnasium 1.0's semantics, so code written against gymnasium.spaces runs unchanged.
"""

from __future__ import annotations

import numpy as np

try:  # the real thing when installed
    import gymnasium as _gym
    from gymnasium import spaces as _gym_spaces
except ImportError:  # not packaged for Debian: the stand-ins below
    _gym = None
    _gym_spaces = None

GYMNASIUM = _gym is not None


def np_random(seed=None):
    """Gymnasium's seeding.np_random: a PCG64 Generator from SeedSequence(seed)."""
    if seed is not None and not (isinstance(seed, (int, np.integer)) and seed >= 0):
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    seq = np.random.SeedSequence(None if seed is None else int(seed))
    return np.random.Generator(np.random.PCG64(seq)), seq.entropy


class Space:
    """Base of the stand-ins: shape, dtype, a seeded generator, `x in space`."""

    def __init__(self, shape=None, dtype=None, seed=None):
        self._shape = None if shape is None else tuple(int(s) for s in shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self):
        return self._shape

    @property
    def np_random(self):
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        self._np_random, entropy = np_random(seed)
        return [entropy]

    def contains(self, x) -> bool:
        raise NotImplementedError

    def __contains__(self, x) -> bool:
        return self.contains(x)


class Box(Space):
    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.shape(low) else np.shape(high)
        super().__init__(shape, dtype, seed)
        self.low = np.full(self.shape, low, dtype=dtype)
        self.high = np.full(self.shape, high, dtype=dtype)

    def contains(self, x) -> bool:
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError("Box.sample takes no mask")
        if np.issubdtype(self.dtype, np.integer):
            return self.np_random.integers(self.low, self.high, endpoint=True,
                                           dtype=self.dtype)
        return self.np_random.uniform(self.low, self.high).astype(self.dtype)

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape
                and self.dtype == other.dtype and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high))


class Discrete(Space):
    def __init__(self, n, seed=None, start=0):
        super().__init__((), np.int64, seed)
        self.n = np.int64(n)
        self.start = np.int64(start)

    def contains(self, x) -> bool:
        if isinstance(x, int):
            x = np.int64(x)
        elif isinstance(x, (np.generic, np.ndarray)) and (
                np.issubdtype(x.dtype, np.integer) and x.shape == ()):
            x = np.int64(x)
        else:
            return False
        return bool(self.start <= x < self.start + self.n)

    def sample(self, mask=None):
        if mask is None:
            return np.int64(self.start + self.np_random.integers(self.n))
        mask = np.asarray(mask)
        if mask.dtype != np.int8 or mask.shape != (self.n,):
            raise ValueError(f"mask must be int8 of shape ({self.n},)")
        valid = np.flatnonzero(mask == 1)
        if len(valid) == 0:
            return self.start
        return np.int64(self.start + self.np_random.choice(valid))

    def __repr__(self):
        return f"Discrete({self.n})"

    def __eq__(self, other):
        return isinstance(other, Discrete) and self.n == other.n and self.start == other.start


class MultiDiscrete(Space):
    def __init__(self, nvec, dtype=np.int64, seed=None):
        self.nvec = np.asarray(nvec, dtype=dtype)
        super().__init__(self.nvec.shape, dtype, seed)

    def contains(self, x) -> bool:
        if isinstance(x, (list, tuple)):
            x = np.array(x)
        return bool(isinstance(x, np.ndarray) and x.shape == self.shape
                    and np.issubdtype(x.dtype, np.integer)
                    and np.all(x >= 0) and np.all(x < self.nvec))

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError("MultiDiscrete.sample: masks are not supported by the stand-in")
        return (self.np_random.random(self.shape) * self.nvec).astype(self.dtype)

    def __repr__(self):
        return f"MultiDiscrete({self.nvec})"


class MultiBinary(Space):
    def __init__(self, n, seed=None):
        super().__init__((n,) if np.isscalar(n) else tuple(n), np.int8, seed)
        self.n = n

    def contains(self, x) -> bool:
        if isinstance(x, (list, tuple)):
            x = np.array(x)
        return bool(isinstance(x, np.ndarray) and x.shape == self.shape
                    and np.all((x == 0) | (x == 1)))

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError("MultiBinary.sample: masks are not supported by the stand-in")
        return self.np_random.integers(0, 2, self.shape, dtype=self.dtype)

    def __repr__(self):
        return f"MultiBinary({self.n})"


class Dict(Space):
    def __init__(self, spaces, seed=None):
        self.spaces = dict(spaces)
        super().__init__(None, None, None)
        if seed is not None:
            self.seed(seed)

    def seed(self, seed=None):
        # one generator for the dict; subspaces seeded from it (as gymnasium does)
        seeds = super().seed(seed)
        for k, s in self.spaces.items():
            seeds += s.seed(int(self._np_random.integers(np.iinfo(np.int32).max)))
        return seeds

    def contains(self, x) -> bool:
        return (isinstance(x, dict) and x.keys() == self.spaces.keys()
                and all(x[k] in s for k, s in self.spaces.items()))

    def sample(self, mask=None):
        if mask is not None:
            raise ValueError("Dict.sample: masks are not supported by the stand-in")
        return {k: s.sample() for k, s in self.spaces.items()}

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def values(self):
        return self.spaces.values()

    def items(self):
        return self.spaces.items()

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k!r}: {s}" for k, s in self.spaces.items()) + ")"


if GYMNASIUM:  # the env then speaks real gymnasium.spaces
    Space = _gym_spaces.Space  # noqa: F811
    Box = _gym_spaces.Box  # noqa: F811
    Discrete = _gym_spaces.Discrete  # noqa: F811
    MultiDiscrete = _gym_spaces.MultiDiscrete  # noqa: F811
    MultiBinary = _gym_spaces.MultiBinary  # noqa: F811
    Dict = _gym_spaces.Dict  # noqa: F811
