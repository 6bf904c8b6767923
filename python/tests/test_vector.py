"""VectorKitchenEnv: bit-identical to single envs, independent of threads, next-step autoreset."""

import numpy as np
import pytest

import loadkit
from loadkit import checker

N, STEPS, TASK = 4, 90, "toast-bread"


def actions(seed=3):
    return np.random.default_rng(seed).integers(0, 24, size=(STEPS, N))


def run_vector(threads, max_steps=25):
    envs = loadkit.VectorKitchenEnv(N, TASK, seed=40, threads=threads, observation="both",
                                    max_steps=max_steps)
    out = [envs.reset()]
    for a in actions():
        out.append(envs.step(a))
    envs.close()
    return out


def test_threads_do_not_change_bits():
    one = run_vector(1)
    assert checker.data_equivalence(one, run_vector(2), exact=True)
    assert checker.data_equivalence(one, run_vector(3), exact=True)


def test_each_env_equals_a_single_env_with_seed_plus_i():
    vec = run_vector(2)
    acts = actions()
    resets = 0
    for i in range(N):
        env = loadkit.KitchenEnv(TASK, observation="both", max_steps=25)
        obs, info = env.reset(seed=40 + i)
        for k, key in enumerate(obs):
            assert np.array_equal(vec[0][0][key][i], obs[key]), key
        over = False
        for s in range(STEPS):
            vobs, vrew, vterm, vtrunc, vinfo = vec[s + 1]
            if over:  # next-step autoreset: the action is ignored, env i restarts
                obs, info = env.reset()
                rew, term, trunc = 0.0, False, False
                assert vinfo["autoreset"][i]
                resets += 1
            else:
                obs, rew, term, trunc, info = env.step(int(acts[s, i]))
                assert not vinfo["autoreset"][i]
            over = term or trunc
            for key in obs:
                assert np.array_equal(vobs[key][i], obs[key]), (i, s, key)
            assert vrew[i] == np.float32(rew) and vterm[i] == term and vtrunc[i] == trunc
            assert vinfo["state_hash"][i] == info["state_hash"]
            assert np.array_equal(vinfo["action_mask"][i], info["action_mask"])
    assert resets >= N * 3  # 90 steps of 25-step episodes


def test_spaces_batch_and_outputs_are_fresh():
    envs = loadkit.VectorKitchenEnv(3, TASK, threads=2)
    obs, info = envs.reset(seed=0)
    assert obs in envs.observation_space
    assert obs["ego"].shape == (3, 84, 84) and obs["patches"].shape == (3, 20, 32, 32)
    assert envs.action_space.shape == (3,) and envs.single_action_space.n == 168
    kept = {k: v.copy() for k, v in obs.items()}
    for _ in range(5):
        nxt = envs.step(np.zeros(3, np.int64))
        assert not np.shares_memory(nxt[0]["ego"], obs["ego"])
    assert all(np.array_equal(kept[k], obs[k]) for k in obs)
    assert str(envs.metadata["autoreset_mode"]).endswith(("NextStep", "NEXT_STEP"))
    # seeded reset: env i from seed + i, so env 1 of seed 0 is env 0 of seed 1
    a, _ = envs.reset(seed=0)
    b, _ = envs.reset(seed=1)
    assert np.array_equal(a["ego"][1], b["ego"][0])
    envs.close()
    envs.close()


def test_bad_input_raises():
    envs = loadkit.VectorKitchenEnv(2, TASK, threads=1)
    with pytest.raises(RuntimeError, match="step before reset"):
        envs.step([0, 0])
    envs.reset()
    with pytest.raises(IndexError, match="env 1: action 500 is outside"):
        envs.step([0, 500])
    with pytest.raises(ValueError, match="actions must have shape \\(2,\\)"):
        envs.step([0, 0, 0])
    with pytest.raises(TypeError, match="actions must be integers"):
        envs.step([0.5, 1.0])
    with pytest.raises(ValueError, match="num_envs must be in"):
        loadkit.VectorKitchenEnv(0, TASK)
    with pytest.raises(ValueError, match="unknown task"):
        loadkit.VectorKitchenEnv(2, "nope")
    envs.close()
    with pytest.raises(RuntimeError, match="closed"):
        envs.step([0, 0])


def test_steps_release_the_gil():
    """While another thread is inside one long vector step, this thread runs Python: it
    takes time stamps in the first half of that step."""
    import threading
    import time
    envs = loadkit.VectorKitchenEnv(96, TASK, threads=1)
    envs.reset()
    zeros = np.zeros(96, np.int64)
    ran_during = False
    for _ in range(3):  # a loaded machine may deschedule this thread for one attempt
        started, done, span, stamps = threading.Event(), threading.Event(), {}, []

        def run():
            started.set()
            span["begin"] = time.perf_counter()
            envs.step(zeros)  # one C++ call of ~96 observations
            span["end"] = time.perf_counter()
            done.set()

        t = threading.Thread(target=run)
        t.start()
        started.wait()
        last = 0.0
        while not done.is_set():
            now = time.perf_counter()
            if now - last > 2e-4:
                stamps.append(now)
                last = now
        t.join()
        # with the GIL held this thread's first stamp comes only once the C++ call returned
        # (measured: at 75-96% of the span, which this thread's own run afterwards extends)
        b, e = span["begin"], span["end"]
        if any(b < x < b + 0.5 * (e - b) for x in stamps):
            ran_during = True
            break
    envs.close()
    assert ran_during, "no Python ran in this thread during a vector step: is the GIL held?"
