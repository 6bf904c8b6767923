#!/usr/bin/env python3
"""Every numeric flag of every command refuses bad values in one line (cli/number_flags.h).

    python3 tests/cli/number_flags_test.py build/loadkit

The flags are read from each command's --help (TYPE and range, e.g. `--steps UINT:1..1000`,
`--lr FLOAT:(0, 1)`, `--patch INT:32|64`), so a flag added later is covered without editing
this file. For each flag, each value class (just outside the range at either end, so negative
for a count, overflowing 64 bits, NaN, infinite, not a number, empty) must give exit status 2 and exactly one line
on stderr that names the flag, within a timeout (an accepted value would start the command).
Then empty --out / --csv / --frames / --resume values are refused and leave no file behind,
and an accepted value is the number that was checked (no octal, no wrapped -1).
"""
import os
import re
import subprocess
import sys
import tempfile

BINARY = os.path.abspath(sys.argv[1])
TIMEOUT = 20  # seconds per run; a refused flag takes milliseconds
failures = []
runs = 0

INT64_MIN = -(1 << 63)


def run(args, cwd):
    global runs
    runs += 1
    try:
        p = subprocess.run([BINARY] + args, cwd=cwd, capture_output=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return None, b"", b""
    return p.returncode, p.stdout, p.stderr


def expect_refused(args, names, cwd):
    """Exit 2, one stderr line that mentions every string of `names`, no stdout."""
    rc, out, err = run(args, cwd)
    shown = " ".join(repr(a) if a == "" or " " in a else a for a in args)
    if rc is None:
        failures.append(f"hang ({TIMEOUT} s): loadkit {shown}")
        return
    lines = err.decode(errors="replace").splitlines()
    problems = []
    if rc != 2:
        problems.append(f"exit {rc}")
    if len(lines) != 1:
        problems.append(f"{len(lines)} stderr lines")
    for n in names:
        if lines and n not in lines[0]:
            problems.append(f"message lacks {n!r}")
    if out:
        problems.append("wrote to stdout")
    if problems:
        failures.append(f"loadkit {shown}: {', '.join(problems)}: {lines[:2]}")


def commands():
    """[(argv prefix, help text)] of every leaf subcommand."""
    found = []

    def walk(prefix):
        rc, out, _ = run(prefix + ["--help"], tempfile.gettempdir())
        text = out.decode()
        subs = []
        if "Subcommands:" in text:
            for line in text.split("Subcommands:", 1)[1].splitlines()[1:]:
                m = re.match(r"^  (\S+)\s", line)
                if not m:
                    break
                subs.append(m.group(1))
        if subs:
            for s in subs:
                walk(prefix + [s])
        else:
            found.append((prefix, text))

    walk([])
    return found


# TYPE, then the validator's description: LO..HI, A|B|C, or [lo, hi] / (lo, hi) and mixes
FLAG = re.compile(
    r"^\s+(?:-\w, )?(--[\w-]+) (UINT|INT|FLOAT)"
    r"(?::(-?\d+\.\.\d+|\d+(?:\|\d+)+|[\[(][^\])]*[\])]))?")


def bad_values(kind, rng):
    if kind in ("UINT", "INT") and rng and ".." in rng:
        lo, hi = (int(x) for x in rng.split(".."))
        vals = [str(hi + 1), "18446744073709551616"]
        if lo - 1 >= INT64_MIN:
            vals.append(str(lo - 1))  # -1 for a count, -2 for a flag whose -1 means "all"
        return vals + ["nan", "1.5", ""]
    if kind in ("UINT", "INT") and rng and "|" in rng:
        allowed = [int(x) for x in rng.split("|")]
        return ["-1", str(max(allowed) + 1), str(min(allowed) + 1), "nan"]
    if kind == "FLOAT" and rng:
        lo_s, hi_s = rng[1:-1].split(", ")
        lo, hi = float(lo_s), float(hi_s)
        vals = ["nan", "-inf", "1e999", "abc"]
        vals.append(lo_s if rng[0] == "(" else repr(lo - max(1.0, abs(lo))))
        vals.append(hi_s if rng[-1] == ")" else repr(hi + max(1.0, abs(hi))))
        return vals
    raise AssertionError(f"{kind} flag without a range: {rng!r}")


def main():
    scratch = tempfile.mkdtemp(prefix="loadkit_flags_")
    flags = 0
    for prefix, text in commands():
        for line in text.splitlines():
            m = FLAG.match(line)
            if not m:
                continue
            flag, kind, rng = m.groups()
            flags += 1
            if not rng:
                failures.append(f"loadkit {' '.join(prefix)} {flag} {kind}: no range in --help")
                continue
            for v in bad_values(kind, rng):
                expect_refused(prefix + [flag, v], [flag], scratch)
    if flags < 40:
        failures.append(f"only {flags} numeric flags found in --help (parser out of date?)")

    # the cases, literally
    for args, flag in [
        (["train", "--steps", "-1"], "--steps"),
        (["train", "--steps", "99999999999999999999"], "--steps"),
        (["train", "--resume", "no_such_run", "--steps", "99999999999999999999"], "--steps"),
        (["record", "--task", "fill-cup", "--out", "x.trace", "--seed", "-1"], "--seed"),
        (["record", "--task", "fill-cup", "--out", "x.trace", "--seed",
          "18446744073709551616"], "--seed"),
        (["eval", "--checkpoint", "no.bin", "--seed", "-1"], "--seed"),
        (["eval", "--checkpoint", "no.bin", "--seed", "18446744073709551616"], "--seed"),
        (["dataset", "--out", "x.lkds", "--max-sequences", "-2"], "--max-sequences"),
        (["probe", "--dataset", "x.lkds", "--random-init", "compact", "--lr", "nan"], "--lr"),
    ]:
        expect_refused(args, [flag], scratch)

    # empty paths: refused by name, nothing written (no ".tmp", no files in the directory)
    for args, flag in [
        (["train", "--task", "fill-cup", "--preset", "tiny", "--steps", "10", "--out", ""],
         "--out"),
        (["train", "--resume", ""], "--resume"),
        (["record", "--task", "fill-cup", "--steps", "5", "--out", ""], "--out"),
        (["dataset", "--kitchens", "1", "--out", ""], "--out"),
        (["probe", "--dataset", "x.lkds", "--random-init", "compact", "--out", ""], "--out"),
        (["render", "--task", "fill-cup", "--out", ""], "--out"),
        (["slim", "run", "--out", ""], "--out"),
        (["report", "run", "--out", ""], "--out"),
        (["explain", "--checkpoint", "x.bin", "--csv", ""], "--csv"),
        (["replay", "x.trace", "--frames", ""], "--frames"),
    ]:
        expect_refused(args, [flag], scratch)
    left = os.listdir(scratch)
    if left:
        failures.append(f"refused commands left files behind: {left}")

    # an accepted value is the number that was checked: decimal with leading zeros, not octal
    rc, out, err = run(["record", "--task", "cook-potato", "--seed", "007", "--steps", "010",
                        "--out", "ok.trace"], scratch)
    if rc != 0 or not re.search(rb"^recorded 10 steps .* seed 7 ", out, re.M):
        failures.append(f"record --seed 007 --steps 010: exit {rc}, {out!r} {err!r}")

    for f in failures:
        print("FAIL:", f)
    print(f"{flags} numeric flags, {runs} runs, {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
