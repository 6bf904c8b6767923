#!/usr/bin/env python3
"""The same trace and the same tiny training run under other environments: identical bytes.

    python3 tests/cli/environment_determinism_test.py build/loadkit SCRATCH_DIR

Variants: CPU 0 and CPU 1 (taskset, where the machine has 2 cores), an empty environment
(env -i), the C.UTF-8 and POSIX locales, two far-apart time zones (POSIX TZ strings, no tzdata needed), MALLOC_PERTURB_ (fresh
and freed heap memory filled with a pattern) and another working directory with relative
paths. Each variant records a trace (`loadkit record`) and trains a tiny LOAD run; against
the first variant:

- the trace, episodes.bin and metrics.csv without its wall-clock column (steps_per_sec)
  are byte-identical, and the final weights hash is the same;
- checkpoint.bin is byte-identical except in the words that depend on the wall clock: the
  run is trained twice in the first variant, and the bytes in which those two differ (the
  training seconds and the checksum over them), widened to the 8-byte words around them,
  are the only ones another variant may differ in.

The checkpoint is not compared under the variants named in the environment variable
LOADKIT_ENV_SKIP_CHECKPOINT (comma-separated, e.g. "malloc-perturb"): a replay ring that
saves never-written bytes shows exactly there. Every skipped comparison is printed.
"""
import os
import re
import shutil
import subprocess
import sys

sys.dont_write_bytecode = True  # no __pycache__ beside the sources
from cli_checks import TINY_LOAD_RUN, verdict  # noqa: E402

BINARY = os.path.abspath(sys.argv[1])
SCRATCH = os.path.abspath(sys.argv[2])
TIMEOUT = 300

RECORD = ["record", "--task", "cook-potato", "--seed", "7", "--steps", "400"]


def locale_available(name):
    try:
        out = subprocess.run(["locale", "-a"], capture_output=True, text=True).stdout
    except OSError:
        return False
    return name.lower().replace("-", "") in out.lower().replace("-", "").split()


def variants():
    """(name, argv prefix, extra environment or None for env -i, cwd subdirectory)"""
    v = [("base", [], {}, None), ("base-again", [], {}, None)]
    if (os.cpu_count() or 1) >= 2 and shutil.which("taskset"):
        v += [("cpu0", ["taskset", "-c", "0"], {}, None), ("cpu1", ["taskset", "-c", "1"], {}, None)]
    else:
        print("SKIPPED variant cpu0/cpu1: needs 2 cores and taskset")
    v.append(("env-i", ["env", "-i"], None, None))
    if locale_available("C.UTF-8"):
        v.append(("locale-c-utf8", [], {"LC_ALL": "C.UTF-8", "LANG": "C.UTF-8"}, None))
    else:
        print("SKIPPED variant locale-c-utf8: locale not installed")
    v.append(("locale-posix", [], {"LC_ALL": "POSIX", "LANG": "POSIX"}, None))
    v.append(("tz-plus14", [], {"TZ": "LKA-14"}, None))
    v.append(("tz-minus3-30", [], {"TZ": "LKB+03:30"}, None))
    v.append(("malloc-perturb", [], {"MALLOC_PERTURB_": "165"}, None))
    v.append(("other-cwd", [], {}, "deeper/still"))
    return v


def run(prefix, args, env_extra, cwd):
    env = None
    if env_extra is not None:
        env = dict(os.environ)
        env.update(env_extra)
    p = subprocess.run(prefix + [BINARY] + args, cwd=cwd, env=env, capture_output=True,
                       timeout=TIMEOUT)
    if p.returncode != 0:
        raise SystemExit(f"FAIL: {' '.join(prefix + args)} exited {p.returncode}: "
                         f"{p.stderr.decode(errors='replace')[-400:]}")
    return p.stdout.decode(errors="replace")


def produce(name, prefix, env_extra, sub):
    home = os.path.join(SCRATCH, name)
    cwd = os.path.join(home, sub) if sub else home
    os.makedirs(cwd)
    # relative output paths from the working directory, so "other-cwd" resolves them itself
    out = os.path.relpath(home, cwd)
    run(prefix, RECORD + ["--out", os.path.join(out, "cook.trace")], env_extra, cwd)
    text = run(prefix, TINY_LOAD_RUN + ["--out", os.path.join(out, "run")], env_extra, cwd)
    m = re.search(r"weights ([0-9a-f]{16})", text)
    if not m:
        raise SystemExit(f"FAIL: {name}: no weights hash in {text!r}")
    return home, m.group(1)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def metrics_without_clock(path):
    return [line.rsplit(b",", 1)[0] for line in read(path).splitlines()]


def differing(a, b):
    if len(a) != len(b):
        return None
    return {i for i in range(len(a)) if a[i] != b[i]}


def main():
    shutil.rmtree(SCRATCH, ignore_errors=True)
    os.makedirs(SCRATCH)
    skip_ckpt = {s for s in os.environ.get("LOADKIT_ENV_SKIP_CHECKPOINT", "").split(",") if s}
    results = {}
    for name, prefix, env_extra, sub in variants():
        results[name] = produce(name, prefix, env_extra, sub)
    base_dir, base_weights = results["base"]
    base_ckpt = read(os.path.join(base_dir, "run", "checkpoint.bin"))
    clock = differing(base_ckpt, read(os.path.join(results["base-again"][0], "run",
                                                   "checkpoint.bin")))
    failures = []
    if clock is not None:  # whole words: another pair of runs may share a byte of one
        clock = {j for i in clock for j in range(i - 7, i + 8)}
    if clock is None or len(clock) > 160:
        failures.append(f"two runs in one environment differ in {clock and len(clock)} "
                        "checkpoint bytes (expected only the wall-clock words)")
        clock = set()
    compared = 0
    for name, (home, weights) in results.items():
        if name == "base":
            continue
        if read(os.path.join(home, "cook.trace")) != read(os.path.join(base_dir, "cook.trace")):
            failures.append(f"{name}: trace differs")
        if read(os.path.join(home, "run", "episodes.bin")) != read(
                os.path.join(base_dir, "run", "episodes.bin")):
            failures.append(f"{name}: episodes.bin differs")
        if metrics_without_clock(os.path.join(home, "run", "metrics.csv")) != \
                metrics_without_clock(os.path.join(base_dir, "run", "metrics.csv")):
            failures.append(f"{name}: metrics.csv differs")
        if weights != base_weights:
            failures.append(f"{name}: weights {weights} != {base_weights}")
        if name in skip_ckpt:
            print(f"SKIPPED checkpoint.bin comparison under {name} (LOADKIT_ENV_SKIP_CHECKPOINT)")
        else:
            d = differing(read(os.path.join(home, "run", "checkpoint.bin")), base_ckpt)
            if d is None:
                failures.append(f"{name}: checkpoint.bin has another size")
            elif not d <= clock:
                extra = sorted(d - clock)
                failures.append(f"{name}: checkpoint.bin differs in {len(extra)} bytes that "
                                f"do not depend on the clock, from offset {extra[0]}")
        compared += 1
    return verdict(failures, f"{compared} variants against base, {len(clock)} wall-clock "
                   f"checkpoint bytes, weights {base_weights}", "environment-determinism-ok")


if __name__ == "__main__":
    sys.exit(main())
