"""Keep a failing episode as a trace file, replay it exactly, and branch back into it.

    PYTHONPATH=build/python /usr/bin/python3 examples/replay_failing_seed.py --task cook-potato

1. Plays a seeded random agent from reset(seed) for seeds 0, 1, 2, ... until an episode
   ends without success (the "failing seed"), snapshotting the kitchen at --branch-at.
2. Writes that episode as a trace (the CLI's format: `loadkit replay FILE` reads it) and
   replays it: every step's kitchen and observation hashes are checked.
3. Restores the snapshot with set_state and replays the rest of the episode from it: the
   same state hashes, step for step, as a debugger returning to that step would see.
"""

import argparse
import os
import sys
import tempfile

import numpy as np

import loadkit


def play(env, seed, max_steps, branch_at):
    """One episode of a seeded random agent; returns actions, hashes, success, snapshot."""
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    actions, hashes, snap = [], [], None
    for k in range(max_steps):
        if k == branch_at:
            snap = env.get_state()
        mask = info["action_mask"]
        a = int(rng.choice(np.flatnonzero(mask)))
        obs, reward, terminated, truncated, info = env.step(a)
        actions.append(a)
        hashes.append(info["state_hash"])
        if terminated or truncated:
            return actions, hashes, info["success"], snap
    return actions, hashes, False, snap


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--task", default="cook-potato", choices=loadkit.tasks())
    ap.add_argument("--max-steps", type=int, default=120, help="episode limit (truncation)")
    ap.add_argument("--branch-at", type=int, default=40, help="step of the snapshot")
    ap.add_argument("--out", default=None, help="trace file (default: a temporary file)")
    a = ap.parse_args()
    if not 0 <= a.branch_at < a.max_steps:
        ap.error("--branch-at must be in [0, --max-steps)")

    env = loadkit.KitchenEnv(a.task, max_steps=a.max_steps)
    for seed in range(100):
        actions, hashes, success, snap = play(env, seed, a.max_steps, a.branch_at)
        if not success:
            break
    else:
        sys.exit("no failing seed among 0..99")
    print(f"seed {seed} fails: {len(actions)} steps without success")

    out = a.out or os.path.join(tempfile.mkdtemp(), f"{a.task}-seed{seed}.trace")
    loadkit.record(a.task, seed, actions, out, max_steps=a.max_steps)
    r = loadkit.replay(out)
    if r.divergences:
        sys.exit(f"divergence at step {r.step} ({r.first_field}):\n{r.report}")
    print(f"{out}: replayed {r.steps} steps, {r.divergences} divergences")

    env.set_state(snap)
    for k in range(a.branch_at, len(actions)):
        info = env.step(actions[k])[4]
        if info["state_hash"] != hashes[k]:
            sys.exit(f"branch from step {a.branch_at} differs at step {k + 1}")
    print(f"branched back to step {a.branch_at}: steps {a.branch_at + 1}..{len(actions)} "
          f"bit-identical (final hash {hashes[-1]:016x})")


if __name__ == "__main__":
    main()
