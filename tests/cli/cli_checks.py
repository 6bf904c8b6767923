"""What the CLI determinism tests share: the tiny LOAD run they train and their verdict.

    from cli_checks import TINY_LOAD_RUN, verdict   # beside the test script
    rc, out, err = run(loadkit, TINY_LOAD_RUN + ["--out", "run"])
    return verdict(failures, f"{n} variants compared", "environment-determinism-ok")
"""

# A LOAD agent fills the object-record ring; a training episode ends at step 500 and each
# of the two evaluations (and their checkpoints) logs a whole evaluation episode.
TINY_LOAD_RUN = ["train", "--task", "fill-cup", "--agent", "load", "--preset", "tiny",
                 "--seed", "3", "--steps", "600", "--eval-every", "300", "--eval-frames", "520",
                 "--learn-start", "100", "--update-every", "4", "--replay", "1024", "--sil",
                 "1024", "--quiet"]


def verdict(failures, summary, ok_word):
    """Prints every failure, the summary line and, when nothing failed, ok_word (what ctest
    looks for); returns the exit code."""
    for f in failures:
        print("FAIL:", f)
    print(f"{summary}, {len(failures)} failures")
    if not failures:
        print(ok_word)
    return 1 if failures else 0
