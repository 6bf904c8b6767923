"""Trace files shared with the CLI: record/replay from Python, traces of `loadkit record`."""

import os
import subprocess

import numpy as np
import pytest

import loadkit


def test_record_then_replay_has_no_divergence(tmp_path, cli):
    path = str(tmp_path / "py.trace")
    acts = [int(a) for a in np.random.default_rng(2).integers(0, 24, 140)]
    info = loadkit.record("slice-bread", 9, acts, path, max_steps=60)
    assert info["steps"] == 140 and info["resets"] == 2  # 60-step episodes restart
    assert not os.path.exists(path + ".tmp")
    r = loadkit.replay(path)
    assert r.divergences == 0 and r.steps == 140 and r.first_field == "" and r.step == -1
    # the CLI reads it too
    p = subprocess.run([cli, "replay", path], capture_output=True, text=True, check=True)
    assert "replayed 140 steps, 0 divergences" in p.stdout


@pytest.mark.parametrize("visibility,layout", [("pixel-box", 2), ("rendered", 1)])
def test_recorded_trace_is_what_kitchen_env_plays(tmp_path, visibility, layout):
    path = str(tmp_path / "env.trace")
    acts = [int(a) for a in np.random.default_rng(4).integers(0, 40, 90)]
    loadkit.record("fill-cup", 3, acts, path, max_steps=40, visibility=visibility, layout=layout)
    t = loadkit.read_trace(path)
    assert t.task == "fill-cup" and t.seed == 3 and t.rendered and t.policy == "agent"
    assert (t.visibility, t.layout) == (visibility, layout)
    assert t.actions == acts
    assert loadkit.replay(path).divergences == 0
    env = loadkit.KitchenEnv("fill-cup", max_steps=40, visibility=visibility, layout=layout)
    _, info = env.reset(seed=3)
    assert info["state_hash"] == t.initial_hash
    over = False
    for s in t.steps:
        if over:
            env.reset()
        assert (s.reset_seed is not None) == over
        _, _, term, trunc, info = env.step(s.action)
        over = term or trunc
        assert info["state_hash"] == s.data_hash


def test_traces_of_the_cli_replay_and_rerun_in_python(tmp_path, cli):
    path = str(tmp_path / "cli.trace")
    subprocess.run([cli, "record", "--task", "cook-potato", "--seed", "7", "--steps", "120",
                    "--visibility", "rendered", "--out", path], check=True,
                   stdout=subprocess.DEVNULL)
    r = loadkit.replay(path)
    assert r.divergences == 0 and r.steps == 120
    t = loadkit.read_trace(path)
    assert t.policy == "random" and t.rendered
    assert (t.visibility, t.layout) == ("rendered", 2)
    env = loadkit.KitchenEnv("cook-potato", visibility=t.visibility, layout=t.layout)
    _, info = env.reset(seed=t.seed)
    assert info["state_hash"] == t.initial_hash
    checked = 0
    for s in t.steps:
        if s.reset_seed is not None or s.action is None:
            break  # the random policy's own episode seeds, or a target past slot 19
        info = env.step(s.action)[4]
        assert info["state_hash"] == s.data_hash
        checked += 1
    assert checked >= 20


def test_bad_trace_files_raise(tmp_path):
    bad = tmp_path / "bad.trace"
    bad.write_bytes(os.urandom(300))
    with pytest.raises(ValueError):
        loadkit.replay(str(bad))
    with pytest.raises(ValueError, match="cannot open|No such|missing|not"):
        loadkit.replay(str(tmp_path / "missing.trace"))
    good = str(tmp_path / "good.trace")
    loadkit.record("fill-cup", 1, [0, 1, 2], good)
    data = bytearray(open(good, "rb").read())
    data[len(data) // 2] ^= 0x40
    (tmp_path / "flipped.trace").write_bytes(bytes(data))
    with pytest.raises(ValueError):
        loadkit.replay(str(tmp_path / "flipped.trace"))
    with pytest.raises(IndexError, match="action 168 at step 1"):
        loadkit.record("fill-cup", 1, [0, 168], good)
    with pytest.raises(ValueError, match="unknown task"):
        loadkit.record("nope", 1, [0], good)
