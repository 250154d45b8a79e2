"""`grit export vtk` read back with a real VTK reader (the `vtk` package):
the .pvd collection (parsed as XML with the standard library) lists every
frame at its time, and each frame's .vtu (vtkXMLUnstructuredGridReader)
holds the NetCDF frame exactly: positions as points, and every
per-particle variable (velocities, radius, temperature, state, type, …)
as a point-data array named with its units."""

from __future__ import annotations

import subprocess
import xml.etree.ElementTree as ET

import netCDF4
import numpy as np
import pytest

from gritrun import REPO

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

# coupled 2D (temperature), mechanics-only 3D, a cut with damage (state)
SCENES = ["small_sliding", "small_column", "cutting_small"]


def array_name(var) -> str:
    units = getattr(var, "units", "").strip()
    return var.name if units in ("", "1") else f"{var.name} [{units}]"


@pytest.fixture(scope="module", params=SCENES)
def exported(request, grit, tmp_path_factory):
    work = tmp_path_factory.mktemp(request.param)
    nc = work / "run.nc"
    scene = REPO / "tests" / "data" / f"{request.param}.toml"
    run = subprocess.run(
        [str(grit), "run", str(scene), "--out", str(nc)],
        capture_output=True, text=True, cwd=REPO,
    )
    assert run.returncode == 0, run.stderr
    out = work / "vtk"
    exp = subprocess.run(
        [str(grit), "export", "vtk", str(nc), "--out", str(out)],
        capture_output=True, text=True, cwd=REPO,
    )
    assert exp.returncode == 0, exp.stderr
    return request.param, nc, out


def read_vtu(path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    assert grid is not None and grid.GetNumberOfPoints() > 0, path
    return grid


def test_every_frame_and_every_per_particle_variable(exported):
    scene, nc, out = exported
    root = ET.parse(out / "run.pvd").getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    sets = root.findall("./Collection/DataSet")
    with netCDF4.Dataset(nc) as ds:
        times = np.asarray(ds["time"][:], dtype=float)
        atoms = len(ds.dimensions["atom"])
        per_atom = [
            v for v in ds.variables.values()
            if v.dimensions in (("frame", "atom"), ("frame", "atom", "spatial"))
        ]
        names = {v.name for v in per_atom}
        assert {"coordinates", "velocities", "radius", "type"} <= names
        if scene == "small_sliding":
            assert "temperature" in names
        if scene == "cutting_small":
            assert "state" in names
        assert len(sets) == len(times) > 1
        for k, (entry, t) in enumerate(zip(sets, times)):
            assert float(entry.get("timestep")) == t, k
            grid = read_vtu(out / entry.get("file"))
            assert grid.GetNumberOfPoints() == atoms
            assert grid.GetNumberOfCells() == atoms
            assert all(grid.GetCellType(c) == vtk.VTK_VERTEX for c in range(atoms))
            points = vtk_to_numpy(grid.GetPoints().GetData())
            assert points.dtype == np.float64
            np.testing.assert_array_equal(points, np.asarray(ds["coordinates"][k], dtype=float))
            data = grid.GetPointData()
            arrays = {data.GetArrayName(i) for i in range(data.GetNumberOfArrays())}
            expected = {array_name(v) for v in per_atom if v.name != "coordinates"}
            assert arrays == expected, (k, arrays ^ expected)
            for v in per_atom:
                if v.name == "coordinates":
                    continue
                got = vtk_to_numpy(data.GetArray(array_name(v)))
                want = np.asarray(v[k])
                assert got.shape == want.shape, v.name
                if np.issubdtype(want.dtype, np.integer):
                    assert np.issubdtype(got.dtype, np.integer), v.name
                else:
                    assert got.dtype == np.float64, v.name
                np.testing.assert_array_equal(got, want, err_msg=f"{v.name}, frame {k}")


def test_units_are_in_the_array_names(exported):
    scene, _, out = exported
    grid = read_vtu(out / "run_0000.vtu")
    data = grid.GetPointData()
    arrays = {data.GetArrayName(i) for i in range(data.GetNumberOfArrays())}
    if scene == "cutting_small":  # a scene in the reduced units of its particle size
        assert {"velocities [D/t_D]", "radius [D]", "type"} <= arrays
    else:
        assert {"velocities [m/s]", "radius [m]", "type"} <= arrays
    assert ("temperature [K]" in arrays) == (scene == "small_sliding")
    assert ("state" in arrays) == (scene == "cutting_small")
