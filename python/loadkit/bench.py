"""python3 -m loadkit.bench [--json]: steps per second from Python beside the C++ rates.

    PYTHONPATH=build/python python3 -m loadkit.bench --json

Measured on one core each (thread CPU time, closer to an idle core on a shared machine;
wall rates are printed too): a single KitchenEnv with pixel observations; a
VectorKitchenEnv of 16 envs on one thread; the same 16-env steps in C++ without Python
(the extension's own loop, outputs into buffers allocated once) - their ratio is Python's
overhead; and `loadkit bench render --json` (observations only, no kitchen step) from the
same run when the CLI is found. Actions are a fixed random sequence over navigation and
the interactions on the first two visible objects. The Python and C++ runs are interleaved
--repeat times and the best of each counts.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

from . import _loadkit as _C
from .env import KitchenEnv
from .vector import VectorKitchenEnv


def _actions(steps, n, seed):
    return np.random.default_rng(seed).integers(0, 24, size=(steps, n), dtype=np.int64)


def _timed(fn):
    c0, t0 = time.thread_time(), time.perf_counter()
    fn()
    return time.perf_counter() - t0, time.thread_time() - c0


def bench_single(task, steps, seed):
    env = KitchenEnv(task, observation="pixels")
    acts = [int(a) for a in _actions(steps, 1, seed)[:, 0]]
    env.reset(seed=seed)
    kept = []

    def run():
        done = False
        for a in acts:
            if done:
                env.reset()
            obs, r, term, trunc, info = env.step(a)
            done = term or trunc
        kept.append(obs)

    wall, cpu = _timed(run)
    env.close()
    return {"steps": steps, "steps_per_sec": steps / wall, "steps_per_cpu_sec": steps / cpu}


def bench_copy(task, calls, seed):
    """Microseconds per fresh observation: new numpy arrays + the copy + the info dict
    (what keeps handed-out arrays immutable), without a kitchen step."""
    env = KitchenEnv(task, observation="pixels")
    env.reset(seed=seed)
    core = env._core

    def run():
        for _ in range(calls):
            core.observation()

    wall, cpu = _timed(run)
    env.close()
    return {"calls": calls, "us_per_obs": 1e6 * cpu / calls}


def bench_vector(task, steps, num_envs, threads, seed):
    envs = VectorKitchenEnv(num_envs, task, seed=seed, threads=threads)
    acts = _actions(steps, num_envs, seed)
    envs.reset()

    def run():
        for s in range(steps):
            envs.step(acts[s])

    wall, cpu = _timed(run)
    envs.close()
    n = steps * num_envs
    out = {"num_envs": num_envs, "threads": threads, "steps": n, "steps_per_sec": n / wall}
    if threads == 1:
        out["steps_per_cpu_sec"] = n / cpu
    return out


def bench_core(task, steps, num_envs, seed):
    r = _C.bench_core(task, 32, 1, _actions(steps, num_envs, seed), seed)
    return {"num_envs": num_envs, "threads": 1, "steps": r["steps"],
            "steps_per_sec": r["steps"] / r["seconds"],
            "steps_per_cpu_sec": r["steps"] / r["cpu_seconds"]}


def find_cli():
    here = os.path.dirname(os.path.abspath(__file__))
    for cand in (os.environ.get("LOADKIT_CLI"), os.path.join(here, "..", "..", "loadkit"),
                 shutil.which("loadkit")):
        if cand and os.path.isfile(cand) and os.access(cand, os.X_OK):
            return os.path.normpath(cand)
    return None


def bench_cli_render(cli, task, obs):
    p = subprocess.run([cli, "bench", "render", "--json", "--task", task, "--obs", str(obs)],
                       capture_output=True, text=True, check=True)
    return json.loads(p.stdout)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m loadkit.bench", description=__doc__.split("\n")[0])
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    ap.add_argument("--task", default="cook-potato")
    ap.add_argument("--steps", type=int, default=4000, help="single-env steps")
    ap.add_argument("--vector-steps", type=int, default=250, help="steps of the 16-env vector")
    ap.add_argument("--num-envs", type=int, default=16)
    ap.add_argument("--threads", type=int, default=2, help="threads of the extra vector run")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=3, help="interleaved runs; the best counts")
    ap.add_argument("--cli", default=None, help="the loadkit binary (default: next to the package)")
    a = ap.parse_args(argv)
    if min(a.steps, a.vector_steps, a.num_envs, a.repeat, a.threads) < 1:
        ap.error("--steps, --vector-steps, --num-envs, --repeat and --threads must be positive")

    # interleaved repeats, best of each: on a shared machine the best run is the closest
    # to an idle core, and interleaving exposes Python and C++ to the same load
    best = {}
    for _ in range(a.repeat):
        for name, run in (("single", lambda: bench_single(a.task, a.steps, a.seed)),
                          ("vector", lambda: bench_vector(a.task, a.vector_steps, a.num_envs, 1,
                                                          a.seed)),
                          ("core", lambda: bench_core(a.task, a.vector_steps, a.num_envs,
                                                      a.seed))):
            r = run()
            if name not in best or r["steps_per_cpu_sec"] > best[name]["steps_per_cpu_sec"]:
                best[name] = r
    single, vector, core = best["single"], best["vector"], best["core"]
    threaded = bench_vector(a.task, a.vector_steps, a.num_envs, a.threads, a.seed)
    copy = bench_copy(a.task, a.steps, a.seed)
    out = {"bench": "python", "task": a.task, "fingerprint": _C.fingerprint(), "repeat": a.repeat,
           "single": single, "vector": vector, "vector_cpp": core,
           "vector_threads": threaded, "fresh_arrays": copy,
           "fresh_arrays_share": copy["us_per_obs"] * 1e-6 * single["steps_per_cpu_sec"],
           "vector_overhead": 1.0 - vector["steps_per_cpu_sec"] / core["steps_per_cpu_sec"]}
    if a.cli and not (os.path.isfile(a.cli) and os.access(a.cli, os.X_OK)):
        ap.error(f"--cli {a.cli}: not an executable file")
    cli = a.cli or find_cli()
    if cli:
        r = bench_cli_render(cli, a.task, a.vector_steps * a.num_envs)
        out["cli_render"] = {"obs_per_sec": r["obs_per_sec"], "obs_per_cpu_sec": r["obs_per_cpu_sec"]}
        out["single_vs_render"] = single["steps_per_cpu_sec"] / r["obs_per_cpu_sec"]
        out["vector_vs_render"] = vector["steps_per_cpu_sec"] / r["obs_per_cpu_sec"]
    if a.json:
        print(json.dumps(out))
    else:
        print(f"single env ({a.task}, pixels): {single['steps_per_cpu_sec']:.0f} steps/s cpu, "
              f"{single['steps_per_sec']:.0f} wall")
        print(f"vector x{a.num_envs}, 1 thread: {vector['steps_per_cpu_sec']:.0f} steps/s cpu; "
              f"same steps in C++: {core['steps_per_cpu_sec']:.0f}; Python overhead "
              f"{100 * out['vector_overhead']:.1f}%")
        print(f"vector x{a.num_envs}, {threaded['threads']} threads: "
              f"{threaded['steps_per_sec']:.0f} steps/s wall")
        print(f"fresh arrays per observation: {copy['us_per_obs']:.1f} us "
              f"({100 * out['fresh_arrays_share']:.1f}% of a single-env step)")
        if cli:
            print(f"loadkit bench render: {out['cli_render']['obs_per_cpu_sec']:.0f} obs/s cpu")
    return 0


if __name__ == "__main__":
    sys.exit(main())
