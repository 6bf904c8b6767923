"""Policy.load: a trained checkpoint acts from Python as it does in the CLI."""

import subprocess

import numpy as np
import pytest

import loadkit


def test_greedy_policy_plays_the_cli_trace(tmp_path, cli, checkpoint):
    policy = loadkit.Policy.load(checkpoint)
    assert policy.task == "fill-cup" and policy.agent == "load" and policy.observation == "pixels"
    trace = str(tmp_path / "agent.trace")
    subprocess.run([cli, "record", "--policy", checkpoint, "--seed", "4", "--steps", "60",
                    "--epsilon", "0", "--out", trace], check=True, stdout=subprocess.DEVNULL)
    t = loadkit.read_trace(trace)
    env = policy.make_env()
    obs, info = env.reset(seed=4)
    played = 0
    for s in t.steps:
        if s.reset_seed is not None:
            obs, info = env.reset()
        a = policy.act(obs, info)
        assert a == s.action, f"step {played}"
        obs, _, term, trunc, info = env.step(a)
        assert info["state_hash"] == s.data_hash
        played += 1
    assert played == 60


def test_q_values_match_the_greedy_action(checkpoint):
    policy = loadkit.Policy.load(checkpoint)
    env = policy.make_env()
    obs, info = env.reset(seed=8)
    for k in range(10):
        q = policy.q_values(obs)
        assert q.dtype == np.float32 and q.shape == (168,)
        valid = info["action_mask"] == 1
        assert np.all(np.isfinite(q[valid])) and np.all(q[~valid] == -np.inf)
        assert policy.act(obs) == int(np.argmax(q))
        obs, _, _, _, info = env.step(k % 8)


def test_epsilon_draws_are_seeded(checkpoint):
    env = loadkit.KitchenEnv("fill-cup")
    obs, _ = env.reset(seed=1)
    a = loadkit.Policy.load(checkpoint, epsilon=1.0, seed=5)
    b = loadkit.Policy.load(checkpoint, epsilon=1.0, seed=5)
    xs = [a.act(obs) for _ in range(20)]
    assert xs == [b.act(obs) for _ in range(20)] and len(set(xs)) > 1


def test_bad_input_raises(tmp_path, checkpoint):
    with pytest.raises(RuntimeError):
        loadkit.Policy.load(str(tmp_path / "missing.bin"))
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"\0" * 100)
    with pytest.raises(RuntimeError):
        loadkit.Policy.load(str(junk))
    policy = loadkit.Policy.load(checkpoint)
    obs, _ = policy.make_env().reset(seed=1)
    with pytest.raises(TypeError, match="obs\\['ego'\\] must be a numpy array of dtype uint8"):
        policy.act({**obs, "ego": obs["ego"].astype(np.float32)})
    with pytest.raises(ValueError, match="obs has no 'patches'"):
        policy.act({k: v for k, v in obs.items() if k != "patches"})
    with pytest.raises(ValueError, match="epsilon must lie in"):
        policy.act(obs, epsilon=2.0)
    with pytest.raises(ValueError, match="patches must be 20 x 32 x 32"):
        policy.act({**obs, "patches": np.zeros((20, 64, 64), np.uint8)})


def test_a_policy_acts_in_the_listing_and_layout_it_was_trained_in(tmp_path, cli):
    # an agent indexes the objects of its own listing: make_env() builds that kitchen, and
    # its greedy actions there are those of the CLI's trace step for step
    out = tmp_path / "l1"
    subprocess.run([cli, "train", "--task", "fill-cup", "--agent", "oracle", "--preset", "tiny",
                    "--steps", "40", "--eval-every", "40", "--eval-frames", "10", "--learn-start",
                    "20", "--replay", "1024", "--sil", "1024", "--visibility", "rendered",
                    "--layout", "1", "--out", str(out), "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    policy = loadkit.Policy.load(str(out / "checkpoint.bin"))
    assert policy.visibility == "rendered" and policy.layout == 1
    env = policy.make_env()
    assert env.visibility == "rendered" and env.layout == 1
    policy.check_env(env)
    with pytest.raises(ValueError, match="trained in .*'rendered', 1"):
        policy.check_env(loadkit.KitchenEnv("fill-cup", observation="oracle"))
    trace = str(tmp_path / "l1.trace")
    subprocess.run([cli, "record", "--policy", str(out / "checkpoint.bin"), "--seed", "2",
                    "--steps", "40", "--epsilon", "0", "--out", trace], check=True,
                   stdout=subprocess.DEVNULL)
    t = loadkit.read_trace(trace)
    assert t.visibility == "rendered" and t.layout == 1
    obs, info = env.reset(seed=2)
    for k, s in enumerate(t.steps):
        if s.reset_seed is not None:
            obs, info = env.reset()
        a = policy.act(obs, info)
        assert a == s.action, f"step {k}"
        obs, _, _, _, info = env.step(a)
        assert info["state_hash"] == s.data_hash, f"step {k}"
