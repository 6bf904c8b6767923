"""Shared fixtures: the CLI binary of the same build, and one tiny trained checkpoint."""

import os
import subprocess

import pytest

import loadkit


def cli_path():
    p = os.environ.get("LOADKIT_CLI")
    if not p:  # BUILD/python/loadkit/__init__.py -> BUILD/loadkit
        p = os.path.join(os.path.dirname(loadkit.__file__), "..", "..", "loadkit")
    p = os.path.normpath(p)
    if not os.path.isfile(p):
        pytest.fail(f"the loadkit CLI of this build is missing: {p} (set LOADKIT_CLI)")
    return p


@pytest.fixture(scope="module")
def cli():
    return cli_path()


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory, cli):
    """A LOAD agent trained for 120 steps (tiny preset): enough weights to act with."""
    out = tmp_path_factory.mktemp("run") / "fill-cup-load"
    subprocess.run([cli, "train", "--task", "fill-cup", "--agent", "load", "--preset", "tiny",
                    "--seed", "2", "--steps", "120", "--eval-every", "60", "--eval-frames", "30",
                    "--learn-start", "20", "--update-every", "2", "--replay", "1024",
                    "--sil", "1024", "--out", str(out), "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    return str(out / "checkpoint.bin")
