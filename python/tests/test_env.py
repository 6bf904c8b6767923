"""KitchenEnv: the Gymnasium API, its checks, and errors with the C++ message."""

import copy
import warnings

import numpy as np
import pytest

import loadkit
from loadkit import checker, spaces

TASK = "fill-cup"


@pytest.fixture
def env():
    e = loadkit.KitchenEnv(TASK, observation="both", render_mode="rgb_array")
    yield e
    e.close()


def test_check_env_passes_with_warnings_as_errors(env):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        checker.check_env(env)


def test_check_env_every_observation_mode_and_patch():
    for mode, patch in (("pixels", 32), ("oracle", 32), ("pixels", 64)):
        e = loadkit.KitchenEnv("slice-bread", observation=mode, patch=patch)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            checker.check_env(e)
        e.close()


def test_the_checker_catches_a_broken_env(env):
    """The checks can fail: an env that ignores the seed, or returns a float mask."""

    class Unseeded(loadkit.KitchenEnv):
        def reset(self, *, seed=None, options=None):
            return super().reset(seed=None if seed is None else seed + self._n(), options=options)

        def _n(self):
            self.k = getattr(self, "k", 0) + 1
            return self.k

    with pytest.raises(AssertionError, match="non-deterministic"):
        checker.check_reset(Unseeded(TASK))

    class FloatMask(loadkit.KitchenEnv):
        def step(self, action):
            obs, r, t, u, info = super().step(action)
            obs["loc"] = obs["loc"].astype(np.float64)
            return obs, r, t, u, info

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(UserWarning, match="dtype"):
            checker.check_step(FloatMask(TASK))


@pytest.mark.skipif(not loadkit.GYMNASIUM, reason="gymnasium is not installed (not packaged for "
                    "Debian); test_check_env_passes_with_warnings_as_errors makes its checks")
def test_gymnasium_check_env(env):
    from gymnasium.utils.env_checker import check_env
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


def test_spaces_and_observation_layout(env):
    obs, info = env.reset(seed=3)
    assert set(obs) == {"ego", "patches", "mask", "boxes", "loc", "oracle"}
    assert obs["ego"].shape == (84, 84) and obs["ego"].dtype == np.uint8
    assert obs["patches"].shape == (20, 32, 32) and obs["patches"].dtype == np.uint8
    assert obs["mask"].shape == (20,) and obs["mask"].dtype == np.int8
    assert obs["boxes"].shape == (20, 4) and obs["boxes"].dtype == np.int16
    assert obs["loc"].shape == (6,) and obs["loc"].dtype == np.float32
    assert obs["oracle"].shape == (20, 14) and obs["oracle"].dtype == np.float32
    assert env.action_space.n == 8 + 8 * 20 == loadkit.NUM_ACTIONS
    n = int(obs["mask"].sum())
    assert list(obs["mask"]) == [1] * n + [0] * (20 - n)
    m = info["action_mask"]
    assert m.dtype == np.int8 and m.shape == (168,)
    assert m[:8].all() and m[8:8 + 8 * n].all() and not m[8 + 8 * n:].any()
    assert not obs["patches"][n:].any() and not obs["oracle"][n:].any()
    assert set(info) >= {"action_mask", "success", "step", "state_hash"}
    assert info["step"] == 0 and info["success"] is False
    # the stand-in (or gymnasium's) masked sample only picks valid actions
    env.action_space.seed(5)
    for _ in range(50):
        assert m[env.action_space.sample(mask=m)] == 1
    assert obs in env.observation_space


def test_rewards_termination_and_truncation_as_the_kitchen():
    e = loadkit.KitchenEnv("slice-bread", max_steps=5)
    e.reset(seed=1)
    for k in range(5):
        obs, reward, terminated, truncated, info = e.step(6)  # RotateRight never succeeds
        assert reward == pytest.approx(-0.04) and isinstance(reward, float)
        assert terminated is False and truncated is (k == 4)
        assert info["step"] == k + 1 and info["action_ok"] is True
    with pytest.raises(RuntimeError, match="episode is over"):
        e.step(0)


def test_same_seed_same_episode_and_seed_chain():
    a, b = loadkit.KitchenEnv(TASK), loadkit.KitchenEnv(TASK)
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    assert checker.data_equivalence(oa, ob, exact=True)
    rng = np.random.default_rng(0)
    for _ in range(80):
        act = int(rng.integers(0, 24))
        ra, rb = a.step(act), b.step(act)
        assert checker.data_equivalence(ra, rb, exact=True)
        if ra[2] or ra[3]:
            a.reset(), b.reset()
    # unseeded resets continue the chain of the last seeded one
    a.reset(seed=11), b.reset(seed=12)
    assert a.reset()[1]["state_hash"] != b.reset()[1]["state_hash"]
    b.reset(seed=11)
    assert a.reset(seed=11)[1]["state_hash"] == b.reset(seed=11)[1]["state_hash"]
    assert a.reset()[1]["state_hash"] == b.reset()[1]["state_hash"]


def test_handed_out_arrays_are_never_changed(env):
    obs, info = env.reset(seed=2)
    frame = env.render()
    kept = copy.deepcopy((obs, info, frame))
    later = []
    for k in range(30):
        later.append(env.step((0, 0, 6)[k % 3]))  # MoveAhead, MoveAhead, RotateRight
        assert not np.shares_memory(later[-1][0]["ego"], obs["ego"])
        assert not np.shares_memory(later[-1][4]["action_mask"], info["action_mask"])
    env.render()
    # the scene did change, so a view into a reused buffer would have shown it
    assert not np.array_equal(later[-1][0]["ego"], obs["ego"])
    assert checker.data_equivalence((obs, info), kept[:2], exact=True)
    assert np.array_equal(frame, kept[2])
    first = copy.deepcopy(later[0])
    assert checker.data_equivalence(later[0], first, exact=True)


def test_render_is_rgb_uint8(env):
    env.reset(seed=4)
    f = env.render()
    assert f.dtype == np.uint8 and f.shape == (300, 300, 3) and f.std() > 0
    quiet = loadkit.KitchenEnv(TASK)
    quiet.reset(seed=4)
    with pytest.warns(UserWarning, match="render_mode"):
        assert quiet.render() is None


def test_bad_input_raises_with_the_cpp_message(env):
    with pytest.raises(ValueError, match="unknown task 'no-such-task'"):
        loadkit.KitchenEnv("no-such-task")
    with pytest.raises(ValueError, match="patch must be 32 or 64"):
        loadkit.KitchenEnv(TASK, patch=48)
    with pytest.raises(ValueError, match="observation must be one of"):
        loadkit.KitchenEnv(TASK, observation="labels")
    with pytest.raises(ValueError, match="unknown visibility 'geometric'"):
        loadkit.KitchenEnv(TASK, visibility="geometric")
    with pytest.raises(ValueError, match=r"layout 3 does not exist \(this build has 1 to 2\)"):
        loadkit.KitchenEnv(TASK, layout=3)
    with pytest.raises(RuntimeError, match="step before reset"):
        loadkit.KitchenEnv(TASK).step(0)
    env.reset(seed=1)
    with pytest.raises(IndexError, match="action 168 is outside"):
        env.step(168)
    with pytest.raises(IndexError, match="action -1 is outside"):
        env.step(-1)
    with pytest.raises(TypeError, match="action must be an integer"):
        env.step(1.5)
    with pytest.raises(TypeError, match="action must be an integer"):
        env.step(np.float32(2))
    env.step(np.int64(3))  # numpy integers are actions
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"spawn": 3})
    env.close()
    env.close()  # twice is fine
    with pytest.raises(RuntimeError, match="closed"):
        env.step(0)
    with pytest.raises(RuntimeError, match="closed"):
        env.reset(seed=1)


def test_the_layouts_and_listings_are_other_kitchens():
    # the knife's home is the difference between layouts 1 and 2: same seed, other states
    hashes = {}
    for layout in (1, 2):
        for visibility in ("pixel-box", "rendered"):
            e = loadkit.KitchenEnv("slice-bread", layout=layout, visibility=visibility)
            assert (e.layout, e.visibility) == (layout, visibility)
            _, info = e.reset(seed=5)
            hashes[layout, visibility] = info["state_hash"]
    assert hashes[1, "pixel-box"] != hashes[2, "pixel-box"]
    assert hashes[1, "rendered"] != hashes[2, "rendered"]
    default = loadkit.KitchenEnv("slice-bread")
    assert (default.visibility, default.layout) == ("pixel-box", 2)


def test_standin_spaces_behave_like_gymnasium():
    b = spaces.Box(0, 255, (2, 3), np.uint8)
    b.seed(1)
    x = b.sample()
    assert x.dtype == np.uint8 and x in b
    b.seed(1)
    assert np.array_equal(b.sample(), x)
    assert np.zeros((2, 3), np.float64) not in b  # float64 does not cast to uint8
    assert np.zeros((3, 2), np.uint8) not in b
    d = spaces.Discrete(5)
    assert 4 in d and 5 not in d and np.int64(0) in d and 1.0 not in d
    mb = spaces.MultiBinary(3)
    assert np.array([0, 1, 1], np.int8) in mb and np.array([0, 2, 1]) not in mb
    dd = spaces.Dict({"a": b, "m": mb})
    dd.seed(3)
    s1 = dd.sample()
    dd.seed(3)
    assert checker.data_equivalence(s1, dd.sample(), exact=True) and s1 in dd
    assert {"a": x} not in dd
