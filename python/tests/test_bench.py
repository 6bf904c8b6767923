"""python3 -m loadkit.bench --json prints the rates it measured."""

import json
import os
import subprocess
import sys


def test_bench_json(cli):
    p = subprocess.run([sys.executable, "-m", "loadkit.bench", "--json", "--steps", "200",
                        "--vector-steps", "8", "--num-envs", "4", "--repeat", "1", "--cli", cli],
                       capture_output=True, text=True, check=True, env=dict(os.environ))
    r = json.loads(p.stdout)
    for k in ("single", "vector", "vector_cpp", "vector_threads"):
        assert r[k]["steps_per_sec"] > 0, k
    assert r["vector"]["steps"] == r["vector_cpp"]["steps"] == 32
    assert r["cli_render"]["obs_per_sec"] > 0
    assert -1.0 < r["vector_overhead"] < 1.0
    bad = subprocess.run([sys.executable, "-m", "loadkit.bench", "--steps", "0"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "must be positive" in bad.stderr
