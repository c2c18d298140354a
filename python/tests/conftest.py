"""Shared fixtures: the CLI binary the package is checked against."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def _cli() -> pathlib.Path:
    """The `splinetess` binary: $SPLINETESS_CLI, else the cargo target dir's debug build."""
    if os.environ.get("SPLINETESS_CLI"):
        return pathlib.Path(os.environ["SPLINETESS_CLI"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "debug" / "splinetess"


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI with arguments; fails (never skips) when the binary is missing."""
    path = _cli()
    assert path.exists(), f"no CLI binary at {path}: build it (cargo build) or set SPLINETESS_CLI"

    def run(*args, check=True):
        r = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True)
        if check:
            assert r.returncode == 0, f"splinetess {' '.join(map(str, args))}: {r.stderr}"
        return r

    return run
