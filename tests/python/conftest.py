"""Fixtures: the grit binary and one run of the small scene in gritrun.py."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from gritrun import Run, grit_binary, run_grit, scene_text


@pytest.fixture(scope="session")
def grit() -> Path:
    path = grit_binary()
    if not (path.is_file() and os.access(path, os.X_OK)):
        pytest.skip(
            f"grit binary not found at {path} (build it with `cargo build --release` "
            "or set GRIT); `make test` builds it first"
        )
    return path


@pytest.fixture(scope="session")
def impact_run(grit, tmp_path_factory) -> Run:
    """One successful run of the two-sphere scene, shared by the reader tests."""
    run = run_grit(grit, tmp_path_factory.mktemp("impact"), scene_text())
    assert run.proc.returncode == 0, (
        f"grit run failed ({run.proc.returncode})\nstdout:\n{run.proc.stdout}\n"
        f"stderr:\n{run.proc.stderr}"
    )
    assert run.out.is_file(), f"no trajectory written at {run.out}"
    assert run.summary_path.is_file(), f"no summary written at {run.summary_path}"
    return run
