"""A coupled run (tests/data/small_sliding.toml) read back with netCDF4 and
OVITO: the temperatures carry their unit, agree with the summary, and OVITO
sees them as a particle property; the heat series add up."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest

from gritrun import REPO, run_grit


@pytest.fixture(scope="module")
def sliding_run(grit, tmp_path_factory):
    text = (REPO / "tests" / "data" / "small_sliding.toml").read_text()
    run = run_grit(grit, tmp_path_factory.mktemp("sliding"), text, name="sliding")
    assert run.proc.returncode == 0, run.proc.stderr
    return run


def test_temperatures_and_heat_series(sliding_run):
    s = sliding_run.summary
    t = s["thermal"]
    with netCDF4.Dataset(sliding_run.out) as ds:
        last = len(ds.dimensions["frame"]) - 1
        temperature = np.asarray(ds["temperature"][last], dtype=float)
        assert ds["temperature"].units == "K"
        # the extremes of the last frame are the summary's, exactly
        assert float(temperature.min()) == t["temperature"]["min"]
        assert float(temperature.max()) == t["temperature"]["max"]
        assert t["temperature"]["max"] > 294.0, "the third body heats up"
        # the walls are held at 293.15 K
        group = np.asarray(ds["group"][last])
        assert np.all(temperature[group > 0] == 293.15)
        # series in the file end at the summary's totals (relative 1e-12)
        assert float(ds["thermal_energy"][last]) == pytest.approx(t["thermal_energy"], rel=1e-12)
        assert float(ds["heat_handed_over"][last]) == pytest.approx(t["heat_handed_over"], rel=1e-12)
        labels = [str(netCDF4.chartostring(row)).strip() for row in ds["heat_into_labels"][:]]
        assert labels == ["lower", "upper"]
        heat_into = np.asarray(ds["heat_into"][last], dtype=float)
        for k, name in enumerate(labels):
            assert heat_into[k] == pytest.approx(t["heat_into"][name]["heat_in"], rel=1e-12)
        # heat stored + absorbed by the walls = heat handed over (sequential: none in transit),
        # to round-off of the heat content
        absorbed = float(np.sum(np.asarray(ds["reservoir_heat"][last], dtype=float)))
        stored = float(ds["thermal_energy"][last])
        handed = float(ds["heat_handed_over"][last])
        assert absorbed > 0.0
        assert stored + absorbed == pytest.approx(handed, rel=1e-9)
        assert ds.getncattr("grit_status") == "complete"


def test_ovito_sees_the_temperature(sliding_run):
    ovito_io = pytest.importorskip("ovito.io")
    pipeline = ovito_io.import_file(str(sliding_run.out))
    with netCDF4.Dataset(sliding_run.out) as ds:
        last = len(ds.dimensions["frame"]) - 1
        data = pipeline.compute(last)
        np.testing.assert_array_equal(
            np.asarray(data.particles["temperature"][...]), np.asarray(ds["temperature"][last])
        )
