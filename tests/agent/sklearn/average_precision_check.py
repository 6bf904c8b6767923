#!/usr/bin/python3
"""Scores fixed cases with sklearn.metrics.average_precision_score for the C++ cross-check.

Usage: /usr/bin/python3 average_precision_check.py CASES OUT
  CASES: "cases K", then per case "case n C", n lines of C scores (float32, %.9g) and
         n lines of C 0/1 labels.
  OUT:   per case one line: the sklearn macro AP over all C columns (average="macro",
         empty columns included as sklearn does), then each column's AP, all %.17g.
Exits 77 with a message on stderr when sklearn is not importable (the test then skips).
Run by tests/agent/average_precision_test.cc (SklearnCrossCheck).
"""
import sys
import warnings

try:
    import numpy as np
    from sklearn.metrics import average_precision_score
except ImportError as e:  # pragma: no cover
    sys.stderr.write("sklearn not available: %s\n" % e)
    sys.exit(77)


def main():
    src, dst = sys.argv[1], sys.argv[2]
    with open(src) as f:
        tokens = f.read().split()
    pos = 0

    def take():
        nonlocal pos
        pos += 1
        return tokens[pos - 1]

    assert take() == "cases"
    k = int(take())
    lines = []
    for _ in range(k):
        assert take() == "case"
        n, c = int(take()), int(take())
        scores = np.array([float(take()) for _ in range(n * c)], dtype=np.float64)
        scores = scores.astype(np.float32).reshape(n, c)
        labels = np.array([int(take()) for _ in range(n * c)], dtype=np.int64).reshape(n, c)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            per = [average_precision_score(labels[:, j], scores[:, j]) for j in range(c)]
            if c == 1:
                macro = per[0]
            else:
                macro = average_precision_score(labels, scores, average="macro")
        lines.append(" ".join("%.17g" % v for v in [macro] + per))
    with open(dst + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    import os
    os.replace(dst + ".tmp", dst)


if __name__ == "__main__":
    main()
