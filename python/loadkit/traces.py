"""Trace files of the CLI from Python: record actions, replay, read.

    info = loadkit.record("fill-cup", 7, actions, "run.trace")   # same kitchen as KitchenEnv
    r = loadkit.replay("run.trace")          # or a trace of `loadkit record`
    assert r.divergences == 0, r.report      # r.first_field names the first differing field
    t = loadkit.read_trace("run.trace")      # header and steps; t.actions for KitchenEnv

A recorded trace is the episode KitchenEnv plays for reset(seed=seed) and these actions,
with reset() (the next chain seed) whenever an episode ends before the actions do.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional

from . import _loadkit as _C


@dataclass
class ReplayResult:
    steps: int             # steps replayed (up to and including a divergent one)
    divergences: int       # 0, or 1: the replay stops at the first divergence
    step: int              # the divergent step (0 = the initial state; -1 = none)
    first_field: str       # e.g. "pose[31]" ("" when only the observation differs)
    data_differs: bool
    obs_differs: bool
    num_fields: int        # differing kitchen fields at that step
    report: str            # the CLI's multi-line report ("" without a divergence)


@dataclass
class TraceStep:
    type: int                  # kitchen ActionType value
    target: int                # visible-object index of an interaction
    reset_seed: Optional[int]  # the episode restarted with this seed before the action
    data_hash: int             # kitchen::hash after the step
    action: Optional[int]      # the env's action index (None when outside Discrete(168))


@dataclass
class Trace:
    task: str
    seed: int
    patch: int
    max_steps: int
    rendered: bool           # a rendered visibility mode (KitchenEnv's) or geometric
    visibility: str          # "pixel-box", "rendered" or "geometric"
    layout: int              # the kitchen's layout (1 or 2)
    end_on_success: bool
    policy: str
    initial_hash: int
    steps: List[TraceStep] = field(default_factory=list)

    @property
    def actions(self) -> List[Optional[int]]:
        return [s.action for s in self.steps]


def record(task: str, seed: int, actions, path: str, *, patch: int = 32,
           max_steps: int = 500, visibility: str = "pixel-box", layout: int = 2) -> dict:
    """Writes the trace of `actions` (env action indices) from reset(seed=seed), in the
    kitchen of KitchenEnv(task, patch=..., max_steps=..., visibility=..., layout=...).

    Returns {"steps", "resets", "final_hash"}. The file is written to PATH.tmp and renamed."""
    acts = [int(a) for a in actions]
    return _C.record(task, int(seed), acts, str(path), int(patch), int(max_steps),
                     str(visibility), int(layout))


def replay(path: str, *, any_build: bool = False) -> ReplayResult:
    """Re-executes a trace and checks every step's hashes (`loadkit replay`).

    A trace of another build raises loadkit.StateError unless any_build; a malformed file
    raises ValueError with the loader's one-line reason."""
    return ReplayResult(**_C.replay(str(path), bool(any_build)))


def _action_index(type_, target):
    if type_ < _C.NUM_NAV_ACTIONS:
        return type_
    if type_ >= _C.NUM_NAV_ACTIONS + _C.NUM_INTERACTIONS or target >= _C.MAX_VISIBLE:
        return None
    return _C.NUM_NAV_ACTIONS + target * _C.NUM_INTERACTIONS + (type_ - _C.NUM_NAV_ACTIONS)


def read_trace(path: str, *, any_build: bool = False) -> Trace:
    d = _C.read_trace(str(path), bool(any_build))
    steps = [TraceStep(t, g, r, h, _action_index(t, g)) for (t, g, r, h) in d.pop("steps")]
    return Trace(steps=steps, **d)
