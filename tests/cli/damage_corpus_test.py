#!/usr/bin/env python3
"""Damaged inputs and abusive flags, fed to every command that reads a file.

    python3 tests/cli/damage_corpus_test.py build/loadkit SCRATCH_DIR [--run-pending]

Builds real inputs with the binary (a trace, a tiny training run, its slim copy, a small
dataset, an action list), then runs each command on damaged copies: empty files,
truncations, bit flips, appended bytes, another format's file, a directory, text files
with bad fields, and abusive flag values. Every run is counted as

- crash: killed by a signal, or a sanitizer report on stderr;
- hang: not finished within the timeout;
- silent acceptance: exit status 0 on damaged input;
- unclear refusal: a non-zero exit whose stderr is not exactly one "loadkit: ..." line;
- refused: a non-zero exit with one line.

and the test requires 0 crashes, hangs, silent acceptances and unclear refusals. One class
is accepted by design: bytes after the episode log's last record are a torn tail (a kill
mid-write), which `train --resume` cuts and reports in one line with exit 0; that case
counts as "cut-reported" only when stderr is exactly that line and the log still holds
every valid record, and as a silent acceptance otherwise.

Classes listed in tests/cli/damage_corpus_pending.txt are known to be accepted today (their
readers do not yet validate what they read); they are not run unless --run-pending is
given, which prints their counts without failing. Remove a class from that file once its
reader refuses the damage, and the test holds it to the rule.
"""
import os
import random
import shutil
import subprocess
import sys

BINARY = os.path.abspath(sys.argv[1])
SCRATCH = os.path.abspath(sys.argv[2])
RUN_PENDING = "--run-pending" in sys.argv[3:]
VERBOSE = "--verbose" in sys.argv[3:]  # print every case that is not refused
HERE = os.path.dirname(os.path.abspath(__file__))
TIMEOUT = 20  # seconds; every case is a small file and a tiny run (a few s under ASan)
SANITIZER_MARKS = (b"ERROR: AddressSanitizer", b"ERROR: LeakSanitizer", b"runtime error:",
                   b"UndefinedBehaviorSanitizer", b"terminate called", b"Aborted")

TRAIN = ["train", "--task", "fill-cup", "--agent", "load", "--preset", "tiny", "--seed", "3",
         "--steps", "240", "--eval-every", "120", "--eval-frames", "60", "--learn-start", "60",
         "--update-every", "4", "--replay", "1024", "--sil", "1024", "--quiet"]


def sh(args, cwd=SCRATCH):
    p = subprocess.run([BINARY] + args, cwd=cwd, capture_output=True, timeout=600)
    if p.returncode != 0:
        raise SystemExit(f"setup failed: loadkit {' '.join(args)}: {p.stderr.decode()[-400:]}")


def read(path):
    with open(path, "rb") as f:
        return f.read()


def write(path, data):
    if os.path.lexists(path):
        os.remove(path)  # a hard link to a good file stays good
    with open(path, "wb") as f:
        f.write(data)


# ---- byte damage of one file: (name, function of the original bytes) ----
def byte_damages(n, seed):
    rng = random.Random(seed)
    d = [("empty", lambda b: b"")]
    for cut in sorted({1, 8, 16, 40, 64, n // 4, n // 2, n - 9, n - 1}):
        if 0 < cut < n:
            d.append((f"truncated-to-{cut}", lambda b, c=cut: b[:c]))
    offsets = sorted({0, 8, 12, 16, 33, 64, 200, n // 3, n // 2, n - 12, n - 1} |
                     {rng.randrange(n) for _ in range(3)})
    for off in offsets:
        if 0 <= off < n:
            bit = rng.randrange(8)
            d.append((f"bit-{bit}-flipped-at-{off}",
                      lambda b, o=off, k=bit: b[:o] + bytes([b[o] ^ (1 << k)]) + b[o + 1:]))
    d.append(("one-byte-appended", lambda b: b + b"\0"))
    d.append(("4-KiB-appended", lambda b: b + bytes(rng.randrange(256) for _ in range(4096))))
    d.append(("doubled", lambda b: b + b))
    d.append(("zeroed-tail", lambda b: b[:n // 2] + bytes(n - n // 2)))
    return d


def text_damages(kind):
    """(name, function of the original text bytes) for metrics.csv and config.txt."""
    common = [
        ("empty", lambda b: b""),
        ("nul-bytes", lambda b: b[:len(b) // 2] + b"\0\0\0" + b[len(b) // 2:]),
        ("non-utf8", lambda b: b[:len(b) // 2] + b"\xff\xfe\xc3" + b[len(b) // 2:]),
        ("huge-line", lambda b: b + b"x" * (1 << 20) + b"\n"),
        ("truncated-mid-line", lambda b: b[:len(b) - 3]),
    ]
    if kind == "metrics":
        def rows(b):
            return b.split(b"\n")

        def first_row_field(b, value):
            r = rows(b)
            f = r[1].split(b",")
            f[0] = value
            r[1] = b",".join(f)
            return b"\n".join(r)

        def success_field(b, value):
            r = rows(b)
            f = r[1].split(b",")
            f[1] = value
            r[1] = b",".join(f)
            return b"\n".join(r)
        return common + [
            ("no-header", lambda b: b"\n".join(rows(b)[1:])),
            ("short-row", lambda b: b.rstrip(b"\n").rsplit(b",", 3)[0] + b"\n"),
            ("nan-step", lambda b: first_row_field(b, b"nan")),
            ("negative-step", lambda b: first_row_field(b, b"-120")),
            ("success-above-1", lambda b: success_field(b, b"1.5")),
        ]

    def field(b, key, value):
        out = []
        for line in b.split(b"\n"):
            if line.split(b" ", 1)[0] == key:
                line = key + b" " + value
            out.append(line)
        return b"\n".join(out)
    return common + [
        ("unknown-task", lambda b: field(b, b"task", b"no-such-task")),
        ("unknown-agent", lambda b: field(b, b"agent", b"no-such-agent")),
        ("nan-lr", lambda b: field(b, b"lr", b"nan")),
        ("garbage-seed", lambda b: field(b, b"seed", b"12abc")),
        ("overflowing-seed", lambda b: field(b, b"seed", b"99999999999999999999")),
        ("duplicate-key", lambda b: b + b"seed 4\n"),
    ]


class Corpus:
    def __init__(self):
        self.counts = {}  # class -> {outcome: n}
        self.examples = {}
        self.pending = set()
        path = os.path.join(HERE, "damage_corpus_pending.txt")
        for line in open(path):
            line = line.split("#", 1)[0].strip()
            if line:
                self.pending.add(line)
        self.skipped = {}
        self.case = 0

    def run(self, cls, args, cwd, damaged=True, ok_if_zero=False):
        """One case of class `cls`; `damaged`: exit 0 is a silent acceptance."""
        exit0 = "accepted" if damaged and not ok_if_zero else "ok"
        self.judge(cls, args, cwd, lambda lines, err: (exit0, err))

    def run_torn_tail(self, cls, args, cwd, log_path, valid, phrase):
        """A torn tail is cut by design: exit 0 is right when stderr is exactly the one line
        that reports the cut (holding `phrase`) and the log at `log_path` still starts with
        every valid record (`valid`, the bytes before the damage); a refusal must be clean
        as elsewhere."""

        def on_exit0(lines, err):
            reported = len(lines) == 1 and phrase in lines[0]
            kept = read(log_path).startswith(valid)
            if not kept:
                err += b" (valid records were lost)"
            return ("cut-reported" if reported and kept else "accepted"), err

        self.judge(cls, args, cwd, on_exit0)

    def judge(self, cls, args, cwd, on_exit0):
        """Runs one case and counts its outcome: a signal or a sanitizer report is a crash, a
        timeout a hang, a non-zero exit a refusal when stderr is one "loadkit: " line
        (unclear otherwise), and exit 0 whatever `on_exit0(stderr lines, stderr)` says."""
        if cls in self.pending and not RUN_PENDING:
            self.skipped[cls] = self.skipped.get(cls, 0) + 1
            return
        try:
            p = subprocess.run([BINARY] + args, cwd=cwd, capture_output=True, timeout=TIMEOUT)
            rc, err = p.returncode, p.stderr
            lines = err.decode(errors="replace").splitlines()
            if rc < 0 or any(m in err for m in SANITIZER_MARKS):
                outcome = "crash"
            elif rc == 0:
                outcome, err = on_exit0(lines, err)
            else:
                clear = len(lines) == 1 and lines[0].startswith("loadkit: ")
                outcome = "refused" if clear else "unclear"
        except subprocess.TimeoutExpired:
            outcome, err = "hang", b""
        c = self.counts.setdefault(cls, {})
        c[outcome] = c.get(outcome, 0) + 1
        if VERBOSE and outcome in ("crash", "hang", "accepted", "unclear"):
            print(f"{outcome}: {cls}: {os.path.basename(cwd)}: loadkit {' '.join(args)}")
        if outcome in ("crash", "hang", "accepted", "unclear"):
            self.examples.setdefault((cls, outcome), (args, err.decode(errors="replace")[-300:]))

    def fresh(self, name):
        self.case += 1
        d = os.path.join(SCRATCH, "cases", f"{self.case:05d}-{name}")
        os.makedirs(d)
        return d


def copy_run(src, dst):
    # checkpoint.bin is only ever replaced (tmp + rename), so a hard link is a safe copy;
    # metrics.csv and episodes.bin are appended to in place and are copied
    os.makedirs(dst)
    for name in os.listdir(src):
        s, d = os.path.join(src, name), os.path.join(dst, name)
        if name == "checkpoint.bin":
            os.link(s, d)
        else:
            shutil.copy(s, d)


def main():
    shutil.rmtree(SCRATCH, ignore_errors=True)
    os.makedirs(SCRATCH)
    # ---- real inputs ----
    sh(["record", "--task", "cook-potato", "--seed", "7", "--steps", "120", "--out",
        "good.trace"])
    sh(TRAIN + ["--out", "run"])
    sh(["slim", "run", "--out", "slim"])
    sh(["dataset", "--kitchens", "1", "--max-sequences", "2", "--random-samples", "20",
        "--stride", "4", "--out", "good.lkds"])
    write(os.path.join(SCRATCH, "actions.txt"), b"MoveAhead,RotateLeft,Pickup:0\n")
    good = {k: os.path.join(SCRATCH, v) for k, v in {
        "trace": "good.trace", "run": "run", "slim": "slim", "dataset": "good.lkds"}.items()}
    trace = read(good["trace"])
    ckpt = read(os.path.join(good["run"], "checkpoint.bin"))
    slim_ckpt = read(os.path.join(good["slim"], "checkpoint.bin"))
    log = read(os.path.join(good["run"], "episodes.bin"))
    dataset = read(good["dataset"])
    metrics = read(os.path.join(good["run"], "metrics.csv"))
    config = read(os.path.join(good["run"], "config.txt"))
    c = Corpus()

    # ---- traces: replay, diff ----
    for name, f in byte_damages(len(trace), 1):
        d = c.fresh("trace-" + name)
        write(os.path.join(d, "t.trace"), f(trace))
        c.run("trace", ["replay", "t.trace"], d)
        c.run("trace", ["diff", good["trace"], "t.trace"], d)

    # ---- run checkpoint: eval, explain, record --policy, train --resume, slim, probe ----
    for label, data, src in (("checkpoint", ckpt, good["run"]),
                             ("slim-checkpoint", slim_ckpt, good["slim"])):
        for name, f in byte_damages(len(data), 2):
            d = c.fresh(label + "-" + name)
            run_dir = os.path.join(d, "run")
            copy_run(src, run_dir)
            damaged = f(data)
            write(os.path.join(run_dir, "checkpoint.bin"), damaged)
            trailing = name in ("one-byte-appended", "4-KiB-appended", "doubled")
            # the policy readers (eval, explain, record, probe) read the header and learner
            # sections only; resume and slim read the whole file
            policy = f"{label}-trailing-bytes" if trailing else f"{label}-policy"
            whole = f"{label}-trailing-bytes" if trailing else f"{label}-resume"
            c.run(policy, ["eval", "--checkpoint", "run/checkpoint.bin", "--episodes", "1"], d)
            c.run(policy, ["explain", "--checkpoint", "run/checkpoint.bin", "--steps", "5",
                           "--quiet"], d)
            c.run(policy, ["record", "--policy", "run/checkpoint.bin", "--steps", "5", "--out",
                           "a.trace"], d)
            c.run(policy, ["probe", "--dataset", good["dataset"], "--checkpoint",
                           "run/checkpoint.bin", "--epochs", "1"], d)
            c.run(whole, ["train", "--resume", "run", "--quiet"], d)
            c.run(whole, ["slim", "run", "--out", "copy"], d)

    # ---- episode log: replay --episode, train --resume, slim ----
    for name, f in byte_damages(len(log), 3):
        d = c.fresh("log-" + name)
        run_dir = os.path.join(d, "run")
        copy_run(good["run"], run_dir)
        write(os.path.join(run_dir, "episodes.bin"), f(log))
        appended = name in ("one-byte-appended", "4-KiB-appended")
        # the last record cannot be read past damage before it (records are read in order)
        if not appended:
            c.run("episode-log-replay", ["replay", "run", "--episode", "3"], d)
        if appended:  # a torn tail after a kill: cut, reported in one line, exit 0
            # slim first: it reads the log as found (resume would cut the tail)
            c.run_torn_tail("episode-log-torn-tail", ["slim", "run", "--out", "copy"], d,
                            os.path.join(d, "copy", "episodes.bin"), log,
                            "left out a torn last record")
            c.run_torn_tail("episode-log-torn-tail", ["train", "--resume", "run", "--quiet"], d,
                            os.path.join(run_dir, "episodes.bin"), log, "cut a torn last record")
        else:
            c.run("episode-log-resume", ["train", "--resume", "run", "--quiet"], d)
            c.run("episode-log-slim", ["slim", "run", "--out", "copy"], d)
    d = c.fresh("log-missing")
    copy_run(good["run"], os.path.join(d, "run"))
    os.remove(os.path.join(d, "run", "episodes.bin"))
    c.run("episode-log-replay", ["replay", "run", "--episode", "0"], d)
    c.run("episode-log-resume", ["train", "--resume", "run", "--quiet"], d)

    # ---- dataset: probe ----
    for name, f in byte_damages(len(dataset), 4):
        d = c.fresh("dataset-" + name)
        write(os.path.join(d, "d.lkds"), f(dataset))
        trailing = name in ("one-byte-appended", "4-KiB-appended", "doubled")
        c.run("dataset-trailing-bytes" if trailing else "dataset",
              ["probe", "--dataset", "d.lkds", "--random-init", "compact", "--epochs", "1"], d)

    # ---- text files of a run: metrics.csv (resume, slim, report), config.txt (report) ----
    for kind, data, fname in (("metrics", metrics, "metrics.csv"),
                              ("config", config, "config.txt")):
        for name, f in text_damages(kind):
            d = c.fresh(f"{kind}-{name}")
            run_dir = os.path.join(d, "run")
            copy_run(good["run"], run_dir)
            write(os.path.join(run_dir, fname), f(data))
            if kind == "metrics":
                c.run("metrics-resume", ["train", "--resume", "run", "--quiet"], d)
                c.run("metrics-slim", ["slim", "run", "--out", "copy"], d)
            c.run(f"{kind}-report", ["report", "run", "--out", "rep"], d)
        d = c.fresh(f"{kind}-dev-zero")
        run_dir = os.path.join(d, "run")
        copy_run(good["run"], run_dir)
        os.remove(os.path.join(run_dir, fname))
        os.symlink("/dev/zero", os.path.join(run_dir, fname))
        c.run(f"{kind}-dev-zero", ["train", "--resume", "run", "--quiet"], d)
        c.run(f"{kind}-dev-zero", ["slim", "run", "--out", "copy"], d)
        c.run(f"{kind}-dev-zero", ["report", "run", "--out", "rep"], d)

    # ---- wrong kinds of file, for every reader ----
    wrong = {"dataset-as-file": good["dataset"], "trace-as-file": good["trace"],
             "text-file": os.path.join(SCRATCH, "actions.txt"), "directory": SCRATCH,
             "missing": os.path.join(SCRATCH, "no-such-file"), "dev-null": "/dev/null"}
    for name, path in wrong.items():
        d = c.fresh("wrong-" + name)
        if name != "trace-as-file":
            c.run("wrong-file", ["replay", path], d)
            c.run("wrong-file", ["diff", good["trace"], path], d)
        if name != "dataset-as-file":
            c.run("wrong-file", ["probe", "--dataset", path, "--random-init", "compact"], d)
        for cmd in (["eval", "--checkpoint", path, "--episodes", "1"],
                    ["explain", "--checkpoint", path, "--steps", "5"],
                    ["record", "--policy", path, "--steps", "5", "--out", "a.trace"],
                    ["probe", "--dataset", good["dataset"], "--checkpoint", path]):
            c.run("wrong-file", cmd, d)
    for name in ("empty-dir", "not-a-run"):
        d = c.fresh("wrong-run-" + name)
        os.makedirs(os.path.join(d, "run"))
        if name == "not-a-run":
            write(os.path.join(d, "run", "checkpoint.bin"), trace)
        c.run("wrong-run", ["train", "--resume", "run"], d)
        c.run("wrong-run", ["slim", "run"], d)
        c.run("wrong-run", ["replay", "run", "--episode", "0"], d)
        c.run("wrong-run", ["report", "run", "--out", "rep"], d)
    d = c.fresh("wrong-actions")
    for actions in ("Frobnicate", "Pickup:99", "Pickup:-1", "Pickup:", "MoveAhead:1:2",
                    "\xff\xfe", "MoveAhead," * 2000 + "Bogus"):
        c.run("render-actions", ["render", "--task", "fill-cup", "--out", "img", "--actions",
                                 actions], d)
    # an encoder is probed only on a dataset of the kitchen layout it learned in
    d = c.fresh("wrong-layout")
    copy_run(good["run"], os.path.join(d, "run"))
    sh(["dataset", "--kitchens", "1", "--max-sequences", "2", "--random-samples", "20",
        "--stride", "4", "--layout", "1", "--out", os.path.join(d, "layout1.lkds")])
    c.run("wrong-layout", ["probe", "--dataset", "layout1.lkds", "--checkpoint",
                           "run/checkpoint.bin", "--epochs", "1"], d)

    # ---- abusive flags on real inputs (the parse refuses them before any file is touched) ----
    d = c.fresh("flags")
    copy_run(good["run"], os.path.join(d, "run"))
    for args in (
            ["train", "--resume", "run", "--steps", "99999999999999999999"],
            ["train", "--resume", "run", "--steps", "-1"],
            ["train", "--resume", "run", "--steps", "0"],
            ["train", "--steps", "-1", "--out", "new"],
            ["train", "--steps", "18446744073709551615", "--out", "new"],
            ["train", "--lr", "nan", "--out", "new"], ["train", "--lr", "inf", "--out", "new"],
            ["train", "--replay", "5000000000", "--out", "new"],
            ["train", "--patch", "48", "--out", "new"], ["train", "--seed", "-1", "--out", "new"],
            ["train", "--out", ""],
            ["record", "--task", "fill-cup", "--seed", "18446744073709551616", "--out", "a"],
            ["record", "--task", "fill-cup", "--steps", "50001", "--out", "a"],
            ["record", "--task", "fill-cup", "--out", ""],
            ["eval", "--checkpoint", "run/checkpoint.bin", "--seed", "-1"],
            ["eval", "--checkpoint", "run/checkpoint.bin", "--epsilon", "nan"],
            ["explain", "--checkpoint", "run/checkpoint.bin", "--epsilon", "-0.1"],
            ["dataset", "--out", "x.lkds", "--max-sequences", "-2"],
            ["dataset", "--out", "x.lkds", "--kitchens", "9"],
            ["dataset", "--out", "x.lkds", "--layout", "3"],
            ["probe", "--dataset", good["dataset"], "--random-init", "compact", "--lr", "nan"],
            ["probe", "--dataset", good["dataset"], "--random-init", "compact", "--epochs", "-1"],
            ["replay", good["trace"], "--until", "-5"],
            ["replay", "run", "--episode", "99999999999"],
            ["render", "--task", "fill-cup", "--out", "img", "--spawn", "81"],
            ["bench", "env", "--steps", "-1"], ["bench", "nets", "--batch", "0"],
            ["bench", "train", "--steps", "99999999999999999999"],
            ["bench", "render", "--obs", "nan"], ["bench", "explore", "--episodes", "-3"]):
        c.run("flags", args, d)
    # an episode index past the log is refused too (the flag is in range)
    c.run("flags", ["replay", "run", "--episode", "2147483647"], d)
    if os.path.exists(os.path.join(d, ".tmp")) or os.path.exists(os.path.join(d, "new")):
        c.counts.setdefault("flags", {})["accepted"] = 1
        c.examples[("flags", "accepted")] = (["train/record --out"], "left files behind")

    # ---- report ----
    total = {}
    failing = []
    for cls in sorted(c.counts):
        counts = c.counts[cls]
        for k, v in counts.items():
            total[k] = total.get(k, 0) + v
        bad = sum(counts.get(k, 0) for k in ("crash", "hang", "accepted", "unclear"))
        tag = "pending" if cls in c.pending else ("FAIL" if bad else "ok")
        print(f"{tag:8} {cls:28} " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
        if bad and cls not in c.pending:
            failing.append(cls)
        if not bad and cls in c.pending:
            print(f"         {cls}: every case passes now; remove it from "
                  "damage_corpus_pending.txt")
    for cls, n in sorted(c.skipped.items()):
        print(f"PENDING  {cls:28} {n} cases not run (damage_corpus_pending.txt)")
    for (cls, outcome), (args, err) in sorted(c.examples.items()):
        if cls in c.pending and not RUN_PENDING:
            continue
        print(f"  e.g. {outcome} in {cls}: loadkit {' '.join(a[:60] for a in args)}\n"
              f"       {err.strip()[-200:]!r}")
    cases = sum(total.values())
    print(f"{cases} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(total.items())) +
          f"; {sum(c.skipped.values())} pending cases not run")
    if failing:
        print("FAILED classes:", ", ".join(failing))
        return 1
    print("damage-corpus-ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
