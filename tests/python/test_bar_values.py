"""The shipped 2D bonded bar, run by grit and read back with netCDF4 and OVITO:
the trajectory's values agree with grit's own summary, and OVITO sees the
per-particle joint counts and the planar layout."""

from __future__ import annotations

import shutil

import netCDF4
import numpy as np
import pytest

from gritrun import REPO, run_grit


@pytest.fixture(scope="module")
def bar_run(grit, tmp_path_factory):
    text = (REPO / "scenarios" / "bar.toml").read_text()
    run = run_grit(grit, tmp_path_factory.mktemp("bar"), text, name="bar")
    assert run.proc.returncode == 0, run.proc.stderr
    return run


def test_last_frame_matches_the_summary(bar_run):
    s = bar_run.summary
    with netCDF4.Dataset(bar_run.out) as ds:
        assert len(ds.dimensions["frame"]) == s["frames"]
        assert len(ds.dimensions["atom"]) == s["particles"]
        last = len(ds.dimensions["frame"]) - 1
        v = np.asarray(ds["velocities"][last], dtype=float)
        m = np.asarray(ds["mass"][last], dtype=float)
        # kinetic energy ½ Σ m v² of the last frame equals the summary's (relative 1e-12)
        kinetic = 0.5 * float(np.sum(m * np.sum(v * v, axis=1)))
        assert kinetic == pytest.approx(s["energies"]["kinetic"], rel=1e-12, abs=1e-300)
        assert float(ds["kinetic_energy"][last]) == pytest.approx(s["energies"]["kinetic"], rel=1e-12)
        assert float(ds["time"][last]) == pytest.approx(s["time"], rel=1e-12)
        assert int(ds["broken_bonds"][last]) == s["broken_bonds"]
        assert s["broken_bonds"] > 0, "the bar is pulled until it breaks"
        # group forces: the series columns are named <group>.<axis>
        labels = [str(netCDF4.chartostring(row)).strip() for row in ds["group_force_labels"][:]]
        forces = np.asarray(ds["group_force"][last], dtype=float)
        for g in s["groups"]:
            for a, axis in enumerate("xyz"):
                k = labels.index(f"{g['name']}.{axis}")
                assert forces[k] == pytest.approx(g["force"][a], rel=1e-12, abs=1e-300)
        # Newton's third law over the groups: the forces add up to zero
        total = np.sum(forces.reshape(-1, 3), axis=0)
        assert np.all(np.abs(total) <= 1e-9 * np.max(np.abs(forces)))
        # a 2D scene: y is 0 in every frame
        assert np.all(np.asarray(ds["coordinates"][:, :, 1]) == 0.0)
        # the joints per particle: at set-up twice the joint count in all
        bonds0 = np.asarray(ds["bonds"][0])
        assert int(bonds0.sum()) == 2 * s["bonds"]
        # detached particles of the summary are those that had joints and have none
        bonds_last = np.asarray(ds["bonds"][last])
        assert int(np.sum((bonds0 > 0) & (bonds_last == 0))) == s["detached"]["bar"]
        assert ds.getncattr("grit_status") == "complete"


def test_ovito_reads_the_bar(bar_run):
    ovito_io = pytest.importorskip("ovito.io")
    pipeline = ovito_io.import_file(str(bar_run.out))
    with netCDF4.Dataset(bar_run.out) as ds:
        last = len(ds.dimensions["frame"]) - 1
        data = pipeline.compute(last)
        np.testing.assert_array_equal(np.asarray(data.particles["bonds"][...]), np.asarray(ds["bonds"][last]))
        np.testing.assert_allclose(
            np.asarray(data.particles["Position"][...]), np.asarray(ds["coordinates"][last]), rtol=0, atol=1e-15
        )
        np.testing.assert_array_equal(
            np.asarray(data.particles["Particle Identifier"][...]), np.arange(1, s_count(ds) + 1)
        )


def s_count(ds) -> int:
    return len(ds.dimensions["atom"])


def test_killed_run_leaves_a_readable_file(grit, tmp_path):
    """A run stopped by SIGKILL half-way leaves every finished frame readable,
    marked as not complete."""
    import signal
    import subprocess
    import time

    scene = tmp_path / "column.toml"
    shutil.copy(REPO / "scenarios" / "column.toml", scene)
    out = tmp_path / "killed.nc"
    proc = subprocess.Popen([str(grit), "run", str(scene), "--out", str(out)], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
    deadline = time.time() + 60
    frames = 0
    while time.time() < deadline and frames < 3:
        time.sleep(0.5)
        if out.exists():
            try:
                with netCDF4.Dataset(out) as ds:
                    frames = len(ds.dimensions["frame"])
            except OSError:
                frames = 0
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert frames >= 3, "the run did not write three frames within a minute"
    with netCDF4.Dataset(out) as ds:
        n = len(ds.dimensions["frame"])
        assert n >= frames
        assert ds.getncattr("grit_status") == "running "
        coords = np.asarray(ds["coordinates"][n - 1], dtype=float)
        assert np.all(np.isfinite(coords))
