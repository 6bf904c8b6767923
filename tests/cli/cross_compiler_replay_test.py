#!/usr/bin/env python3
"""Cross-compiler determinism: what one build records, another build replays exactly.

    python3 tests/cli/cross_compiler_replay_test.py THIS_LOADKIT OTHER_LOADKIT SCRATCH_DIR

OTHER_LOADKIT is a loadkit built by another compiler: scripts/test.sh configures the clang
sanitizer tree with LOADKIT_REFERENCE_BINARY = the GCC Release binary (the environment
variable of the same name overrides it). Exits 77 (ctest: skipped) when it is not given or
not executable, saying so.

The other build records random-policy traces (geometric and rendered visibility), a
scripted-solver trace, and a tiny LOAD training run whose episode log holds training and
evaluation episodes; this build replays every trace (`replay --any-build`: the build
fingerprints differ) with 0 divergences and every logged episode to its logged final
hash. Then the other way round for the traces. What is not compared: network arithmetic
(a checkpoint's weights, Q values, a checkpoint policy's actions), which docs/reliability.md
lists as outside the guarantee.
"""
import os
import re
import shutil
import subprocess
import sys

sys.dont_write_bytecode = True  # no __pycache__ beside the sources
from cli_checks import TINY_LOAD_RUN, verdict  # noqa: E402

SKIP = 77
TIMEOUT = 600

TRACES = [
    ["--task", "cook-potato", "--seed", "7", "--steps", "400"],
    ["--task", "make-salad", "--seed", "3", "--steps", "300", "--visibility", "rendered"],
    ["--task", "toast-bread", "--seed", "5", "--steps", "250", "--visibility", "rendered",
     "--patch", "64"],
    ["--task", "slice-apple-potato-lettuce", "--seed", "2", "--policy", "scripted"],
]


def run(binary, args, cwd):
    p = subprocess.run([binary] + args, cwd=cwd, capture_output=True, timeout=TIMEOUT)
    return p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")


def main():
    this = os.path.abspath(sys.argv[1])
    other = os.environ.get("LOADKIT_REFERENCE_BINARY") or (sys.argv[2] if len(sys.argv) > 2
                                                            else "")
    scratch = os.path.abspath(sys.argv[3] if len(sys.argv) > 3 else "cross_compiler_replay")
    if not other or not os.access(other, os.X_OK):
        print(f"SKIPPED: no other build's loadkit (LOADKIT_REFERENCE_BINARY = {other!r}); "
              "scripts/test.sh passes the GCC Release binary to the clang tree")
        return SKIP
    other = os.path.abspath(other)
    versions = [run(b, ["version"], ".")[1].splitlines()[0] for b in (this, other)]
    print("this: ", versions[0])
    print("other:", versions[1])
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)
    failures = []
    replayed = 0
    for recorder, replayer, tag in ((other, this, "other->this"), (this, other, "this->other")):
        for i, args in enumerate(TRACES):
            name = f"{tag}-{i}.trace"
            rc, out, err = run(recorder, ["record"] + args + ["--out", name], scratch)
            if rc != 0:
                failures.append(f"record {' '.join(args)}: exit {rc}: {err.strip()}")
                continue
            rc, out, err = run(replayer, ["replay", "--any-build", name], scratch)
            replayed += 1
            if rc != 0 or ", 0 divergences" not in out:
                failures.append(f"{tag}: replay of {' '.join(args)}: exit {rc}: "
                                f"{(out + err).strip()[-600:]}")
    # the episode log of a training run by the other build, every record replayed here
    rc, out, err = run(other, TINY_LOAD_RUN + ["--out", "run"], scratch)
    if rc != 0:
        failures.append(f"train: exit {rc}: {err.strip()}")
    episodes = kinds = 0
    seen = set()
    while rc == 0:
        rc2, out, err = run(this, ["replay", "--any-build", "run", "--episode", str(episodes)],
                            scratch)
        if rc2 != 0:
            if episodes == 0 or "final hash" in err:
                failures.append(f"episode {episodes}: exit {rc2}: {err.strip()}")
            break
        m = re.search(r"\((training|evaluation) episode", out)
        seen.add(m.group(1) if m else "?")
        if "final hash matches" not in out:
            failures.append(f"episode {episodes}: {out.strip()}")
        episodes += 1
    kinds = len(seen)
    if rc == 0 and (episodes < 3 or kinds < 2):
        failures.append(f"the log held {episodes} episodes of {sorted(seen)} (expected both "
                        "kinds, at least 3)")
    return verdict(failures, f"{replayed} traces and {episodes} logged episodes "
                   f"({', '.join(sorted(seen))}) replayed across builds",
                   "cross-compiler-replay-ok")


if __name__ == "__main__":
    sys.exit(main())
