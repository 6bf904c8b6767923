"""A random agent in a loadkit kitchen, through the Gymnasium API.

    PYTHONPATH=build/python /usr/bin/python3 examples/random_agent.py --task fill-cup --steps 2000

Draws uniformly among the valid actions of each frame (info["action_mask"]), restarts
finished episodes with reset(), and prints what happened. The same seed prints the same
lines on every run and machine of the same build.
"""

import argparse
import time

import numpy as np

import loadkit


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--task", default="fill-cup", choices=loadkit.tasks())
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--num-envs", type=int, default=4, help="also run a vector env of this size")
    a = ap.parse_args()

    env = loadkit.KitchenEnv(a.task, observation="pixels")
    env.action_space.seed(a.seed)
    obs, info = env.reset(seed=a.seed)
    episodes = successes = 0
    ret, returns = 0.0, []
    t0 = time.perf_counter()
    for _ in range(a.steps):
        action = env.action_space.sample(mask=info["action_mask"])
        obs, reward, terminated, truncated, info = env.step(action)
        ret += reward
        if terminated or truncated:
            episodes += 1
            successes += int(info["success"])
            returns.append(ret)
            ret = 0.0
            obs, info = env.reset()
    dt = time.perf_counter() - t0
    print(f"{a.task}: {a.steps} steps, {episodes} episodes finished, {successes} successes, "
          f"mean return {np.mean(returns) if returns else float('nan'):.3f}, "
          f"final state hash {info['state_hash']:016x} ({a.steps / dt:.0f} steps/s)")
    env.close()

    envs = loadkit.VectorKitchenEnv(a.num_envs, a.task, seed=a.seed)
    obs, info = envs.reset()
    rng = np.random.default_rng(a.seed)
    total = np.zeros(a.num_envs)
    for _ in range(max(1, a.steps // a.num_envs)):
        # a valid action per env: navigation, or an interaction on a visible object
        actions = np.array([rng.choice(np.flatnonzero(m)) for m in info["action_mask"]])
        obs, rewards, terminated, truncated, info = envs.step(actions)
        total += rewards
    print(f"vector of {a.num_envs} ({envs.threads} threads): returns {np.round(total, 2).tolist()}")
    envs.close()


if __name__ == "__main__":
    main()
