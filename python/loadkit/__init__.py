"""loadkit from Python: the deterministic kitchen as a Gymnasium-style environment.

    import loadkit
    env = loadkit.KitchenEnv("fill-cup")                  # Gymnasium API, Dict observations
    envs = loadkit.VectorKitchenEnv(16, "fill-cup")       # batched in C++, GIL released
    loadkit.replay("cook.trace").divergences              # trace files of the CLI
    policy = loadkit.Policy.load("runs/x/checkpoint.bin")  # a trained agent

See docs/python.md for the API, the spaces and the determinism guarantees.
"""

from ._loadkit import NUM_ACTIONS, StateError, fingerprint, tasks
from .env import KitchenEnv, action_name, observation_space
from .policy import Policy
from .spaces import GYMNASIUM
from .traces import ReplayResult, Trace, TraceStep, read_trace, record, replay
from .vector import VectorKitchenEnv

__all__ = ["KitchenEnv", "VectorKitchenEnv", "Policy", "record", "replay", "read_trace",
           "ReplayResult", "Trace", "TraceStep", "StateError", "NUM_ACTIONS", "tasks",
           "fingerprint", "action_name", "observation_space", "GYMNASIUM"]

if GYMNASIUM:  # gymnasium.make("loadkit/Kitchen-v0", task=...)
    import gymnasium as _gym
    if "loadkit/Kitchen-v0" not in _gym.registry:
        _gym.register(id="loadkit/Kitchen-v0", entry_point="loadkit.env:KitchenEnv")
