"""Helpers for the tests: a small generated scene and a way to run grit on it.

The scene text lives in SCENE_TEMPLATE only, so that a change of scene keys is a
change in one place.
"""

from __future__ import annotations

import json
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

# Two steel spheres approaching each other along x (3D, no gravity).
POSITIONS = [[0.0, 0.0, 0.0], [0.0025, 0.0, 0.0]]
VELOCITIES = [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
RADIUS = 0.001

SCENE_TEMPLATE = """\
[units]
length = "m"
mass = "kg"
time = "s"

[domain]
dimension = 3
gravity = [0.0, 0.0, 0.0]

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5
damping = 0.1

[[particles]]
material = "steel"
positions = {positions}
radius = {radius!r}
velocities = {velocities}

[time]
step_fraction = 0.05

[stop]
{stop}

[output]
every = {every}
"""


def scene_text(
    radius: float = RADIUS,
    positions: list = POSITIONS,
    stop: str = "end_time = 2.0e-4",
    every: int = 100,
) -> str:
    return SCENE_TEMPLATE.format(
        positions=json.dumps(positions),
        velocities=json.dumps(VELOCITIES),
        radius=radius,
        stop=stop,
        every=every,
    )


def grit_binary() -> Path:
    return Path(os.environ.get("GRIT", REPO / "target" / "release" / "grit"))


@dataclass
class Run:
    scene: Path
    out: Path
    summary_path: Path
    proc: subprocess.CompletedProcess

    @property
    def summary(self) -> dict:
        return json.loads(self.summary_path.read_text())


def run_grit(grit: Path, workdir: Path, text: str, name: str = "scene") -> Run:
    workdir.mkdir(parents=True, exist_ok=True)
    scene = workdir / f"{name}.toml"
    scene.write_text(text)
    out = workdir / f"{name}.nc"
    summary = workdir / f"{name}.json"
    proc = subprocess.run(
        [str(grit), "run", str(scene), "--out", str(out), "--summary", str(summary)],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=600,
        stdin=subprocess.DEVNULL,
    )
    return Run(scene, out, summary, proc)


