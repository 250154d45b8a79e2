"""grit's NetCDF trajectory, checked with readers grit did not write.

- netCDF4 (Unidata's Python binding): format, AMBER attributes, dimensions,
  labels, units, values against the scene and the run summary.
- OVITO (`ovito` on PyPI): the file is auto-detected as an AMBER trajectory and
  its particle properties carry the values netCDF4 reads.

What OVITO 3.17 exposes for a grit file: coordinates -> Position (float64),
velocities -> Velocity, forces -> Force, radius -> Radius (stored as float32 by
OVITO, so compared to float32 precision), mass -> Mass, id -> Particle
Identifier (int64), type -> Particle Type; other [frame, atom] variables keep
their name (e.g. `group`, `temperature`); [frame] variables (time, scalar
series) become global attributes; [frame, n] series are not particle data and
are skipped.
"""

from __future__ import annotations

import re

import netCDF4
import numpy as np
import pytest

from gritrun import POSITIONS, RADIUS, run_grit, scene_text

# OVITO's names for the AMBER/LAMMPS variables it maps to standard properties.
OVITO_NAMES = {
    "coordinates": "Position",
    "velocities": "Velocity",
    "forces": "Force",
    "radius": "Radius",
    "mass": "Mass",
    "id": "Particle Identifier",
    "type": "Particle Type",
}
# Properties OVITO keeps in single precision.
OVITO_FLOAT32 = {"Radius"}


def text(value) -> str:
    """A char variable or attribute as a Python string."""
    if isinstance(value, str):
        return value
    return str(netCDF4.chartostring(np.asarray(value)))


@pytest.fixture(scope="module")
def dataset(impact_run):
    ds = netCDF4.Dataset(impact_run.out)
    yield ds
    ds.close()


def per_atom_variables(ds):
    """Names of the [frame, atom] and [frame, atom, spatial] variables."""
    return [
        name
        for name, var in ds.variables.items()
        if var.dimensions[:2] == ("frame", "atom") and len(var.dimensions) <= 3
    ]


# --- netCDF4 ---------------------------------------------------------------


def test_format_and_conventions(dataset):
    assert dataset.file_format == "NETCDF3_64BIT_OFFSET"
    assert dataset.getncattr("Conventions") == "AMBER"
    assert dataset.getncattr("ConventionVersion") == "1.0"
    assert dataset.getncattr("program") == "grit"
    assert dataset.getncattr("programVersion")


def test_completion_marker(dataset):
    assert dataset.getncattr("grit_status") == "complete"


def test_dimensions_and_labels(dataset, impact_run):
    dims = dataset.dimensions
    assert dims["frame"].isunlimited()
    assert len(dims["spatial"]) == 3
    assert len(dims["cell_spatial"]) == 3
    assert len(dims["cell_angular"]) == 3
    assert "label" in dims
    assert text(dataset["spatial"][:]) == "xyz"
    assert text(dataset["cell_spatial"][:]) == "abc"
    assert [text(row).strip() for row in dataset["cell_angular"][:]] == ["alpha", "beta", "gamma"]
    summary = impact_run.summary
    assert len(dims["frame"]) == summary["frames"]
    assert len(dims["atom"]) == summary["particles"]
    assert summary["particles"] == len(POSITIONS)
    assert summary["frames"] >= 1 and summary["steps"] >= 1


def test_every_data_variable_has_units(dataset):
    missing = []
    for name, var in dataset.variables.items():
        if var.dtype == np.dtype("S1"):  # char label variables
            continue
        units = getattr(var, "units", "")
        if not (isinstance(units, str) and units.strip()):
            missing.append(name)
    assert not missing, f"variables without a units attribute: {missing}"
    for name in ("coordinates", "cell_origin", "cell_lengths"):
        assert dataset[name].units == "m", name
    assert dataset["time"].units == "s"
    assert dataset["radius"].units == "m"
    assert dataset["cell_angles"].units == "degree"


def test_layout_and_types(dataset):
    for name in ("coordinates", "velocities", "forces"):
        var = dataset[name]
        assert var.dimensions == ("frame", "atom", "spatial"), name
        assert var.dtype == np.float64, name
    assert dataset["radius"].dimensions == ("frame", "atom")
    assert dataset["time"].dimensions == ("frame",)
    assert dataset["cell_lengths"].dimensions == ("frame", "cell_spatial")
    assert dataset["cell_angles"].dimensions == ("frame", "cell_angular")


def test_first_frame_matches_the_scene(dataset):
    coords = np.asarray(dataset["coordinates"][0], dtype=float)
    np.testing.assert_allclose(coords, np.array(POSITIONS), rtol=0, atol=1e-12)
    radius = np.asarray(dataset["radius"][0], dtype=float)
    np.testing.assert_allclose(radius, RADIUS, rtol=0, atol=1e-15)
    times = np.asarray(dataset["time"][:], dtype=float)
    assert times[0] == pytest.approx(0.0, abs=1e-15)
    assert np.all(np.diff(times) > 0), f"time does not increase: {times}"
    np.testing.assert_array_equal(np.asarray(dataset["cell_angles"][:]), 90.0)


# --- OVITO -----------------------------------------------------------------


@pytest.fixture(scope="module")
def pipeline(impact_run):
    ovito_io = pytest.importorskip("ovito.io")
    return ovito_io.import_file(str(impact_run.out))


def test_ovito_sees_every_frame(pipeline, impact_run):
    assert pipeline.source.num_frames == impact_run.summary["frames"]


@pytest.mark.parametrize("which", ["first", "last"])
def test_ovito_properties_match_netcdf(pipeline, dataset, which):
    n_frames = len(dataset.dimensions["frame"])
    frame = 0 if which == "first" else n_frames - 1
    data = pipeline.compute(frame)
    particles = data.particles
    assert particles.count == len(dataset.dimensions["atom"])

    names = per_atom_variables(dataset)
    for required in ("coordinates", "velocities", "forces", "radius", "group"):
        assert required in names, f"{required} missing from the trajectory"

    have = set(particles.keys())
    for name in names:
        prop = OVITO_NAMES.get(name, name)
        assert prop in have, f"netCDF variable {name!r} not exposed by OVITO as {prop!r} ({sorted(have)})"
        got = np.asarray(particles[prop][...])
        want = np.asarray(dataset[name][frame])
        assert got.shape == want.shape, name
        if prop in OVITO_FLOAT32:
            np.testing.assert_allclose(got, want, rtol=1e-6, atol=0, err_msg=name)
        elif np.issubdtype(want.dtype, np.integer):
            np.testing.assert_array_equal(got, want, err_msg=name)
        else:
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=name)

    assert data.attributes["time"] == pytest.approx(float(dataset["time"][frame]), rel=1e-12)


# --- refusal ---------------------------------------------------------------


def test_negative_radius_is_refused(grit, tmp_path):
    text_ = scene_text(radius=-RADIUS)
    line = next(i for i, l in enumerate(text_.splitlines(), 1) if l.startswith("radius"))
    run = run_grit(grit, tmp_path, text_, name="negative")
    assert run.proc.returncode != 0, f"accepted a negative radius:\n{run.proc.stdout}"
    assert "radius" in run.proc.stderr, run.proc.stderr
    assert re.search(rf"\b{line}\b", run.proc.stderr), (
        f"stderr does not name line {line}:\n{run.proc.stderr}"
    )
    assert not run.out.exists(), "a trajectory was written for a refused scene"
