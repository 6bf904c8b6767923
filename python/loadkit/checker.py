"""check_env: the checks of gymnasium.utils.env_checker.check_env (Gymnasium 1.0), without
gymnasium.

    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # as the tests run it
        loadkit.checker.check_env(loadkit.KitchenEnv("fill-cup", render_mode="rgb_array"))

Failures raise AssertionError; what Gymnasium reports as a warning is a UserWarning here.
Checked: spaces (Box bounds finite, low < high, shapes; Discrete n > 0; Dict non-empty),
reset returns (obs, info) with obs in the space; reset(seed=123) twice gives the same
np_random state and observations (and so do the unseeded resets after them); another seed
gives another np_random; reset(options={}); step returns a 5-tuple with bool terminated and
truncated, a finite float reward, a dict info, and obs of the space's dtypes; the same seed
and action give the same obs, reward, terminated and info and leave np_random alone;
rgb_array renders uint8 H x W x 3 for every declared render mode (through env.spec); close
twice.
"""

from __future__ import annotations

import copy
import inspect
import warnings

import numpy as np

from . import spaces


def _warn(msg):
    warnings.warn(msg, UserWarning, stacklevel=3)


def data_equivalence(a, b, exact=False) -> bool:
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(data_equivalence(a[k], b[k], exact) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(data_equivalence(x, y, exact) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        if exact:
            return bool(np.all(a == b))
        return bool(np.allclose(a, b, rtol=1e-5, atol=1e-5))
    return a == b


def _check_space(space, kind):
    assert isinstance(space, spaces.Space), f"{kind} space is not a Space: {type(space)}"
    if isinstance(space, spaces.Box):
        assert space.low.shape == space.shape and space.high.shape == space.shape
        if np.any(space.low == space.high):
            _warn(f"A Box {kind} space maximum and minimum values are equal.")
        elif np.any(space.high < space.low):
            _warn(f"A Box {kind} space low value is greater than a high value.")
        if np.any(np.equal(space.low, -np.inf)):
            _warn(f"A Box {kind} space minimum value is -infinity.")
        if np.any(np.equal(space.high, np.inf)):
            _warn(f"A Box {kind} space maximum value is infinity.")
    elif isinstance(space, spaces.Discrete):
        assert space.n > 0 and space.shape == (), "Discrete space needs n > 0 and shape ()"
    elif isinstance(space, spaces.MultiBinary):
        assert np.all(np.asarray(space.shape) > 0)
    elif isinstance(space, spaces.Dict):
        assert len(space.spaces) > 0, f"an empty Dict {kind} space"
        for s in space.values():
            _check_space(s, kind)


def _check_obs(obs, space, method):
    pre = f"The obs returned by `{method}()`"
    if isinstance(space, spaces.Dict):
        assert isinstance(obs, dict), f"{pre} must be a dict"
        assert obs.keys() == space.spaces.keys(), f"{pre} has keys {list(obs)}"
        for k in space.keys():
            _check_obs(obs[k], space[k], method)
    elif isinstance(space, spaces.Box):
        if not isinstance(obs, np.ndarray):
            _warn(f"{pre} was expecting a numpy array, actual type: {type(obs)}")
        elif obs.dtype != space.dtype:
            _warn(f"{pre} was expecting dtype {space.dtype}, actual {obs.dtype}")
    elif isinstance(space, spaces.MultiBinary):
        if not isinstance(obs, np.ndarray):
            _warn(f"{pre} was expecting a numpy array, actual type: {type(obs)}")
    if obs not in space:
        _warn(f"{pre} is not within the observation space.")


def _rng_state(env):
    return copy.deepcopy(env.unwrapped._np_random).bit_generator.state


def check_reset(env):
    sig = inspect.signature(env.reset)
    assert "seed" in sig.parameters and "options" in sig.parameters
    if sig.parameters["seed"].default is not None:
        _warn("The default seed argument in reset should be `None`")
    result = env.reset()
    assert isinstance(result, tuple) and len(result) == 2, "reset() must return (obs, info)"
    obs, info = result
    assert obs in env.observation_space, "reset() obs is not in the observation space"
    assert isinstance(info, dict), "reset() info must be a dict"
    _check_obs(obs, env.observation_space, "reset")

    obs_1, _ = env.reset(seed=123)
    assert obs_1 in env.observation_space
    assert env.unwrapped._np_random is not None, "reset(seed=...) must seed np_random"
    rng_1 = _rng_state(env)
    obs_2, _ = env.reset()
    assert obs_2 in env.observation_space
    obs_3, _ = env.reset(seed=123)
    rng_3 = _rng_state(env)
    obs_4, _ = env.reset()
    if env.spec is not None and env.spec.nondeterministic is False:
        assert data_equivalence(obs_1, obs_3), "reset(seed=123) is non-deterministic"
        assert data_equivalence(obs_2, obs_4), "reset(seed=123) then reset() is non-deterministic"
        if not data_equivalence(obs_1, obs_3, exact=True):
            _warn("reset(seed=123) observations are not equal although similar.")
        if not data_equivalence(obs_2, obs_4, exact=True):
            _warn("reset(seed=123) then reset() observations are not equal although similar.")
    assert rng_1 == rng_3, "np_random differs between two reset(seed=123)"
    obs_5, _ = env.reset(seed=456)
    assert obs_5 in env.observation_space
    assert _rng_state(env) != rng_1, "np_random is the same for seeds 123 and 456"
    env.reset(options={})


def check_step(env):
    env.reset()
    result = env.step(env.action_space.sample())
    assert isinstance(result, tuple) and len(result) == 5, "step() must return a 5-tuple"
    obs, reward, terminated, truncated, info = result
    if not isinstance(terminated, (bool, np.bool_)):
        _warn(f"`terminated` must be a bool, actual type: {type(terminated)}")
    if not isinstance(truncated, (bool, np.bool_)):
        _warn(f"`truncated` must be a bool, actual type: {type(truncated)}")
    _check_obs(obs, env.observation_space, "step")
    if not (np.issubdtype(type(reward), np.integer) or np.issubdtype(type(reward), np.floating)):
        _warn(f"The reward must be a float, actual type: {type(reward)}")
    elif not np.isfinite(reward):
        _warn("The reward is not finite.")
    assert isinstance(info, dict), "step() info must be a dict"

    # same seed and action: same outcome, np_random untouched by step
    env.action_space.seed(123)
    action = env.action_space.sample()
    env.reset(seed=123)
    obs_0, rew_0, term_0, trunc_0, info_0 = env.step(action)
    rng = _rng_state(env)
    env.reset(seed=123)
    obs_1, rew_1, term_1, trunc_1, info_1 = env.step(action)
    assert _rng_state(env) == rng, "np_random changed in step()"
    assert data_equivalence(obs_0, obs_1), "step observations differ for the same seed and action"
    if not data_equivalence(obs_0, obs_1, exact=True):
        _warn("Step observations are not equal although similar.")
    assert data_equivalence(rew_0, rew_1), "step rewards differ for the same seed and action"
    assert data_equivalence(term_0, term_1, exact=True), "step termination differs"
    assert trunc_0 is False and trunc_1 is False, "the environment truncates after 1 step"
    assert data_equivalence(info_0, info_1), "step info differs for the same seed and action"


def _check_render_return(mode, frame):
    if mode == "rgb_array":
        if not isinstance(frame, np.ndarray):
            _warn(f"rgb_array rendering should return a numpy array, got {type(frame)}")
            return
        if frame.dtype != np.uint8:
            _warn(f"rgb_array rendering should return uint8, got {frame.dtype}")
        if frame.ndim != 3 or frame.shape[2] != 3:
            _warn(f"rgb_array rendering should return H x W x 3, got {frame.shape}")


def check_render(env):
    modes = env.metadata.get("render_modes")
    if modes is None:
        _warn("No render modes declared in metadata['render_modes'].")
        return
    fps = env.metadata.get("render_fps")
    if len(modes) > 0:
        if not isinstance(fps, (int, float)):
            _warn("metadata['render_fps'] should be a number.")
        else:
            assert fps > 0, "metadata['render_fps'] must be positive"
    if env.render_mode is not None:
        assert env.render_mode in modes
        _check_render_return(env.render_mode, env.render())
    if env.spec is None:
        _warn("Not able to test alternative render modes: the environment has no spec.")
        return
    for mode in modes:
        other = env.spec.make(render_mode=mode)
        other.reset()
        _check_render_return(mode, other.render())
        other.close()


def check_close(env):
    if env.spec is None:
        return
    other = env.spec.make()
    other.close()
    try:
        other.close()
    except Exception as e:  # noqa: BLE001 - what gymnasium reports
        _warn(f"Calling close() on a closed environment should be allowed: {e}")


def check_env(env):
    """All of the above, in check_env's order."""
    assert hasattr(env, "action_space") and hasattr(env, "observation_space")
    _check_space(env.action_space, "action")
    _check_space(env.observation_space, "observation")
    if callable(getattr(env, "seed", None)):
        _warn("Official support for the `seed` function is dropped.")
    check_reset(env)
    check_step(env)
    check_render(env)
    check_close(env)
