"""Shared helpers of the Python bindings' tests: the repository's root, and its Rust programs
(the command line `patwin` and the examples), run through `cargo run` so that they are built
when missing (after the root's `cargo test`, as in CI, they are already)."""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def scenario(name):
    return str(ROOT / "scenarios" / f"{name}.json")


def cargo_run(args, check=True):
    """`cargo run --quiet <args>` at the repository's root (debug profile, as `cargo test`
    builds it); the completed process."""
    if shutil.which("cargo") is None:
        pytest.skip("cargo is not on PATH: the Rust side of the comparison cannot run")
    proc = subprocess.run(
        ["cargo", "run", "--quiet", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"cargo run {' '.join(args)}: exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    return proc


def patwin_cli(*args):
    """The command line `patwin <args>` (its exit code says the verdict: not checked)."""
    return cargo_run(["--bin", "patwin", "--", *args], check=False)
