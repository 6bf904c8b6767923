"""get_state / set_state: exact branching, and refusal of foreign bytes."""

import numpy as np
import pytest

import loadkit
from loadkit import checker

TASK = "cook-potato"


def play(env, actions):
    out = []
    for a in actions:
        step = env.step(a)
        out.append(step)
        if step[2] or step[3]:
            break
    return out


def test_branching_continues_bit_identically():
    env = loadkit.KitchenEnv(TASK, observation="both")
    env.reset(seed=21)
    rng = np.random.default_rng(1)
    play(env, [int(a) for a in rng.integers(0, 24, 50)])
    snap = env.get_state()
    tail = [int(a) for a in rng.integers(0, 24, 60)]
    first = play(env, tail)
    # back to the snapshot in the same env, and in a fresh one
    obs, info = env.set_state(snap)
    second = play(env, tail)
    other = loadkit.KitchenEnv(TASK, observation="both")
    other.set_state(snap)
    third = play(other, tail)
    assert checker.data_equivalence(first, second, exact=True)
    assert checker.data_equivalence(first, third, exact=True)
    assert info["step"] == 50


def test_snapshot_keeps_the_seed_chain_and_the_episode_end():
    env = loadkit.KitchenEnv("slice-bread", max_steps=3)
    env.reset(seed=5)
    play(env, [6, 6, 6])
    snap = env.get_state()  # episode over: the next reset() takes the chain's next seed
    h = env.reset()[1]["state_hash"]
    other = loadkit.KitchenEnv("slice-bread", max_steps=3)
    other.set_state(snap)
    with pytest.raises(RuntimeError, match="episode is over"):
        other.step(0)
    assert other.reset()[1]["state_hash"] == h


def test_foreign_bytes_are_refused_with_one_clear_exception():
    env = loadkit.KitchenEnv(TASK)
    env.reset(seed=1)
    snap = env.get_state()
    with pytest.raises(loadkit.StateError, match="another environment \\(task cook-potato"):
        loadkit.KitchenEnv("fill-cup").set_state(snap)
    with pytest.raises(loadkit.StateError, match="another environment"):
        loadkit.KitchenEnv(TASK, patch=64).set_state(snap)
    with pytest.raises(loadkit.StateError, match="another environment"):
        loadkit.KitchenEnv(TASK, max_steps=100).set_state(snap)
    with pytest.raises(loadkit.StateError, match="pixel-box, layout 2; this one: .* layout 1"):
        loadkit.KitchenEnv(TASK, layout=1).set_state(snap)
    with pytest.raises(loadkit.StateError, match="another environment"):
        loadkit.KitchenEnv(TASK, visibility="rendered").set_state(snap)
    other_build = bytearray(snap)
    other_build[24] ^= 0xFF  # the build fingerprint field of the header
    with pytest.raises(loadkit.StateError, match="another build"):
        env.set_state(bytes(other_build))
    damaged = bytearray(snap)
    damaged[1000] ^= 1
    with pytest.raises(loadkit.StateError, match="damaged"):
        env.set_state(bytes(damaged))
    with pytest.raises(loadkit.StateError, match="not a state of this build"):
        env.set_state(snap[:-1])
    with pytest.raises(loadkit.StateError, match="bad magic"):
        env.set_state(b"X" + snap[1:])
    with pytest.raises(TypeError):
        env.set_state("not bytes")
    assert issubclass(loadkit.StateError, ValueError)
    # a refused state leaves the env as it was
    assert env.step(0)[4]["step"] == 1
