"""grit's FMI 2.0 co-simulation FMUs (`grit fmu`, docs/fmi.md), checked by
tools grit did not write:

- FMPy's validator (`fmpy.validation.validate_fmu`) on the FMUs of a coupled
  scene and of a mechanics-only one;
- the mechanical unit alone under `fmpy.simulate_fmu`, against `grit run`;
- the thermal unit alone (heated particles that never touch) under FMPy, against
  `grit run` and against ΔT = P t / C;
- both units coupled by a master written here with FMPy's low-level
  `FMU2Slave` API, the sequential scheme of docs/coupling.md, against the
  in-process coupled `grit run` (one-way and two-way);
- a C program, tests/c/run_unit.c, that dlopens the mechanical unit's library
  with the types of coupling/include/grit_fmi2.h;
- the Crank–Nicolson hot bar (tests/data/hot_bar.toml) coupled here with a
  logger callback: the thermal unit's fmi2DoStep returns fmi2Warning once,
  which FMPy accepts, and the logger gets the in-process run's warning.

Every comparison with `grit run` is asserted to 1e-12 relative; grit's units
are deterministic and the same code runs in both, so the values are expected
to be bit-identical (the tests print whether they are, see `pytest -s`).
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
import tomllib
import zipfile
from dataclasses import dataclass
from pathlib import Path

import fmpy
import netCDF4
import numpy as np
import pytest
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2True,
    fmi2Warning,
)
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu

from gritrun import REPO, run_grit, scene_text

RTOL = 1e-12

# Two steel spheres 0.1 mm apart closing at 2 m/s: they touch after ~40 steps
# and have rebounded by step 200. No [thermal]: `grit fmu` writes only
# mechanical.fmu, whose step is the mechanical Δt; a frame every step.
IMPACT_STEPS = 200
IMPACT = 'title = "fmi impact"\n\n' + scene_text(
    positions=[[0.0, 0.0, 0.0], [0.0021, 0.0, 0.0]],
    stop=f"steps = {IMPACT_STEPS}",
    every=1,
)

# Three particles that never move nor touch (two in a fixed group, one free at
# rest, no gravity, 1 cm apart): no pairs, no dissipation. The fixed group is
# heated by HEATED_POWER, split evenly; the free particle stays at T0.
HEATED_POWER = 100.0
HEATED_C = 500.0  # specific heat
HEATED_T0 = 293.15
HEATED_STEPS = 1000  # mechanical steps; ratio 10: 100 communication steps
HEATED_RATIO = 10
HEATED = f"""\
title = "fmi heated"

[domain]
dimension = 3
gravity = [0.0, 0.0, 0.0]

[[material]]
name = "steel"
density = 7800.0
stiffness = 1.0e5

[[group]]
name = "heated"
motion = "fixed"

[[particles]]
material = "steel"
group = "heated"
positions = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0]]
radius = 0.001

[[particles]]
material = "steel"
positions = [[0.0, 0.01, 0.0]]
radius = 0.0015

[time]
step_fraction = 0.05

[stop]
steps = {HEATED_STEPS}

[output]
every = 100

[thermal]
initial_temperature = {HEATED_T0}

[[thermal.material]]
material = "steel"
conductivity = 50.0
specific_heat = {HEATED_C}

[[thermal.flux]]
group = "heated"
power = {HEATED_POWER}

[coupling]
ratio = {HEATED_RATIO}
"""


# ---------------------------------------------------------------- helpers


@dataclass
class Case:
    """One scene: its `grit run` trajectory and its exported FMUs."""

    scene: Path
    nc: Path
    fmus: dict[str, Path]  # "mechanical" / "thermal" -> .fmu
    config: dict  # the scene, parsed
    stderr: str  # what `grit run` (in-process) wrote on stderr

    def last_frame(self, variable: str) -> np.ndarray:
        with netCDF4.Dataset(self.nc) as ds:
            return np.asarray(ds[variable][len(ds.dimensions["frame"]) - 1], dtype=float)


def export_and_run(grit: Path, workdir: Path, text: str, name: str) -> Case:
    run = run_grit(grit, workdir, text, name=name)
    assert run.proc.returncode == 0, f"grit run failed:\n{run.proc.stdout}\n{run.proc.stderr}"
    out_dir = workdir / "fmu"
    proc = subprocess.run(
        [str(grit), "fmu", str(run.scene), "--out-dir", str(out_dir)],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=300,
        stdin=subprocess.DEVNULL,
    )
    assert proc.returncode == 0, f"grit fmu failed:\n{proc.stdout}\n{proc.stderr}"
    fmus = {p.stem: p for p in sorted(out_dir.glob("*.fmu"))}
    return Case(run.scene, run.out, fmus, tomllib.loads(text), run.proc.stderr)


def step_size(model_description) -> float:
    # FMPy keeps the attribute's text; grit writes the shortest round-trip form
    return float(model_description.defaultExperiment.stepSize)


class Slave:
    """One FMU, unpacked and instantiated through FMPy's FMU2Slave, with its
    value references by variable name (from modelDescription.xml). With a
    `log` list, a logger callback (behind FMPy's printf proxy) appends every
    message as (status, category, message); otherwise FMPy's default logger
    prints them."""

    def __init__(self, fmu: Path, name: str, log: list | None = None):
        self.md = fmpy.read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = fmpy.extract(str(fmu))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.closed = False
        callbacks = None
        if log is not None:

            def record(_env, _instance, status, category, message):
                log.append((status, category.decode(), message.decode()))

            callbacks = fmi2CallbackFunctions()
            callbacks.logger = fmi2CallbackLoggerTYPE(record)
            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
            addLoggerProxy(ctypes.byref(callbacks))
            self.callbacks = callbacks  # alive as long as the instance
        self.fmu.instantiate(callbacks=callbacks)

    def refs(self, names: list[str]) -> list[int]:
        return [self.vr[n] for n in names]

    def close(self, quiet: bool = False):
        """fmi2Terminate and fmi2FreeInstance, once. `quiet`: on the way out
        of a failure, whose exception must not be masked by a refused
        fmi2Terminate."""
        if self.closed:
            return
        self.closed = True
        try:
            self.fmu.terminate()
        except Exception:
            if not quiet:
                raise
        finally:
            self.fmu.freeInstance()
            shutil.rmtree(self.dir, ignore_errors=True)


def per_particle(name: str, n: int) -> list[str]:
    return [f"{name}[{i}]" for i in range(1, n + 1)]


def count_blocks(vr: dict[str, int], name: str) -> int:
    return sum(1 for v in vr if v.startswith(name + "["))


def report(label: str, ours: np.ndarray, theirs: np.ndarray) -> None:
    diff = float(np.max(np.abs(ours - theirs))) if ours.size else 0.0
    same = np.array_equal(ours, theirs)
    print(f"\n{label}: max |difference| = {diff:.3e}, bit-identical: {same}")


# ---------------------------------------------------------------- fixtures


@pytest.fixture(scope="session")
def sliding(grit, tmp_path_factory) -> Case:
    """tests/data/small_sliding.toml as it is: one-way (expansion = 0)."""
    text = (REPO / "tests" / "data" / "small_sliding.toml").read_text()
    return export_and_run(grit, tmp_path_factory.mktemp("fmi_sliding"), text, "sliding")


@pytest.fixture(scope="session")
def sliding_two_way(grit, tmp_path_factory) -> Case:
    """The same scene with the third body's expansion on (β = 1e-3 1/K): two-way."""
    text = (REPO / "tests" / "data" / "small_sliding.toml").read_text()
    assert text.count("expansion = 0.0\n") == 1, "the scene's expansion key moved"
    text = text.replace("expansion = 0.0\n", "expansion = 1.0e-3\n")
    return export_and_run(grit, tmp_path_factory.mktemp("fmi_sliding_2way"), text, "sliding")


@pytest.fixture(scope="session")
def impact(grit, tmp_path_factory) -> Case:
    return export_and_run(grit, tmp_path_factory.mktemp("fmi_impact"), IMPACT, "impact")


@pytest.fixture(scope="session")
def heated(grit, tmp_path_factory) -> Case:
    return export_and_run(grit, tmp_path_factory.mktemp("fmi_heated"), HEATED, "heated")


@pytest.fixture(scope="session")
def hot_bar(grit, tmp_path_factory) -> Case:
    """tests/data/hot_bar.toml as it is: Crank–Nicolson far above its
    monotone limit, one-way."""
    text = (REPO / "tests" / "data" / "hot_bar.toml").read_text()
    return export_and_run(grit, tmp_path_factory.mktemp("fmi_hot_bar"), text, "hot_bar")


@pytest.fixture(scope="session")
def run_unit(tmp_path_factory) -> Path:
    """tests/c/run_unit.c, compiled with the system C compiler."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        pytest.skip("no C compiler (cc or gcc) on PATH")
    exe = tmp_path_factory.mktemp("run_unit") / "run_unit"
    cmd = [
        compiler,
        "-std=c11",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-I",
        str(REPO / "coupling" / "include"),
        str(REPO / "tests" / "c" / "run_unit.c"),
        "-o",
        str(exe),
        "-ldl",
        "-lm",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"{' '.join(cmd)} failed:\n{proc.stdout}\n{proc.stderr}"
    return exe


# ---------------------------------------------------------------- 1. validation


def test_grit_fmu_writes_the_expected_fmus(sliding, impact, heated):
    assert sorted(sliding.fmus) == ["mechanical", "thermal"]
    assert sorted(heated.fmus) == ["mechanical", "thermal"]
    assert sorted(impact.fmus) == ["mechanical"], "a mechanics-only scene has no thermal unit"


@pytest.mark.parametrize(
    "case, unit",
    [
        ("sliding", "mechanical"),
        ("sliding", "thermal"),
        ("impact", "mechanical"),
        ("hot_bar", "thermal"),
    ],
)
def test_fmpy_validate_finds_no_problem(request, case, unit):
    fmu = request.getfixturevalue(case).fmus[unit]
    problems = validate_fmu(str(fmu))
    assert problems == [], f"fmpy validate on {fmu.name} of {case}:\n" + "\n".join(problems)
    md = fmpy.read_model_description(str(fmu))
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.coSimulation.modelIdentifier == f"grit_{unit}"
    assert step_size(md) > 0.0


# ---------------------------------------------------------------- 2. mechanics alone


def test_mechanical_fmu_under_simulate_fmu_matches_grit_run(impact):
    fmu = impact.fmus["mechanical"]
    md = fmpy.read_model_description(str(fmu))
    h = step_size(md)
    with netCDF4.Dataset(impact.nc) as ds:
        t_nc = np.asarray(ds["time"][:], dtype=float)
        x_nc = np.asarray(ds["coordinates"][:, :, 0], dtype=float)  # frame, particle
        v_last = np.asarray(ds["velocities"][-1, :, 0], dtype=float)
    # the FMU's step is the mechanical step: one step per frame
    assert len(t_nc) == IMPACT_STEPS + 1
    assert t_nc[1] == h
    # the spheres did collide and rebound (the comparison is not of a free flight)
    assert v_last[0] < -0.5 and v_last[1] > 0.5

    result = fmpy.simulate_fmu(
        str(fmu),
        stop_time=IMPACT_STEPS * h,
        output_interval=h,
        output=["x[1]", "x[2]"],
    )
    assert len(result) == IMPACT_STEPS + 1
    np.testing.assert_allclose(result["time"], t_nc, rtol=RTOL, atol=0.0)
    x_fmu = np.stack([result["x[1]"], result["x[2]"]], axis=1)
    report("impact x[1], x[2], last frame", x_fmu[-1], x_nc[-1])
    report("impact x[1], x[2], all frames", x_fmu, x_nc)
    np.testing.assert_allclose(x_fmu[-1], x_nc[-1], rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(x_fmu, x_nc, rtol=RTOL, atol=RTOL * np.max(np.abs(x_nc)))


# Output intervals that are not multiples of the mechanical step Δt: the unit
# takes ⌈h / Δt⌉ sub-steps of h / ⌈h / Δt⌉ per communication step.
ARBITRARY_INTERVALS = [2.5, 0.3, 7.01]


def test_mechanical_fmu_takes_any_communication_step(impact):
    """`simulate_fmu` of the two colliding spheres with output intervals of
    2.5, 0.3 and 7.01 Δt (FMPy's steps: (n + 1) i − n i, the last one cut to
    the stop time) reaches the end time and ends within velocity Verlet's
    error of `grit run` (step Δt). The scale of that error is measured here:
    the same FMU at 0.5 Δt (sub-steps of Δt/2) against `grit run`. A step
    Δt' ≤ Δt has an error below the Δt run's, which is ≈ 4/3 of the
    Δt-against-Δt/2 difference for a second-order scheme (≈ 2 of it if the
    contact's onset, a force discontinuity, makes it first order), so each
    run must differ from `grit run` by at most 3 × that difference."""
    fmu = impact.fmus["mechanical"]
    md = fmpy.read_model_description(str(fmu))
    dt = step_size(md)  # the FMU's default step is Δt
    stop = IMPACT_STEPS * dt
    names = ["x[1]", "x[2]", "vx[1]", "vx[2]"]
    x_nc = impact.last_frame("coordinates")[:, 0]
    v_nc = impact.last_frame("velocities")[:, 0]
    with netCDF4.Dataset(impact.nc) as ds:
        assert float(ds["time"][-1]) == pytest.approx(stop, rel=RTOL)
    assert v_nc[0] < -0.5 and v_nc[1] > 0.5, "the spheres collided and rebounded"

    def run(interval: float):
        result = fmpy.simulate_fmu(
            str(fmu), stop_time=stop, output_interval=interval * dt, output=names
        )
        t = float(result["time"][-1])
        assert t == pytest.approx(stop, rel=RTOL), f"{interval} Δt: FMPy ends at {t}"
        x = np.array([result["x[1]"][-1], result["x[2]"][-1]])
        v = np.array([result["vx[1]"][-1], result["vx[2]"][-1]])
        return len(result), x, v

    def unit_clock(interval: float) -> float:
        """The unit's own `time` after FMPy's steps for `interval`, taken
        here through FMU2Slave (simulate_fmu records its own clock)."""
        slave = Slave(fmu, "clock")
        try:
            slave.fmu.setupExperiment(startTime=0.0, stopTime=stop)
            slave.fmu.enterInitializationMode()
            slave.fmu.exitInitializationMode()
            t, n = 0.0, 0
            while t < stop and not np.isclose(t, stop, rtol=1e-5, atol=1e-8 * stop):
                target = min((n + 1) * interval * dt, stop)
                slave.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=target - t)
                t, n = target, n + 1
            (clock,) = slave.fmu.getReal(slave.refs(["time"]))
            slave.close()
        finally:
            slave.close(quiet=True)
        return clock

    _, x_half, v_half = run(0.5)
    scale_x = float(np.max(np.abs(x_half - x_nc)))
    scale_v = float(np.max(np.abs(v_half - v_nc)))
    print(f"\nΔt/2 against grit run (Verlet error scale): |Δx| = {scale_x:.3e}, |Δv| = {scale_v:.3e}")
    assert scale_x > 0.0 and scale_v > 0.0, "a smaller step changes the result"
    for interval in ARBITRARY_INTERVALS:
        frames, x, v = run(interval)
        assert frames == int(np.ceil(IMPACT_STEPS / interval - 1e-9)) + 1, interval
        clock = unit_clock(interval)
        assert clock == pytest.approx(stop, rel=RTOL), f"{interval} Δt: the unit ends at {clock}"
        print(f"{interval} Δt: {frames - 1} communication steps; the unit's time − stop = {clock - stop:.1e}")
        dx = float(np.max(np.abs(x - x_nc)))
        dv = float(np.max(np.abs(v - v_nc)))
        print(
            f"{interval} Δt: |Δx| = {dx:.3e} ({dx / scale_x:.2f} of the scale), "
            f"|Δv| = {dv:.3e} ({dv / scale_v:.2f} of the scale)"
        )
        assert dx <= 3.0 * scale_x, f"{interval} Δt: |Δx| = {dx:e}"
        assert dv <= 3.0 * scale_v, f"{interval} Δt: |Δv| = {dv:e}"


# ---------------------------------------------------------------- 3. thermal alone


def expected_heating(heated: Case, t: float) -> np.ndarray:
    """T0 + P_i t / C_i: the group's power split evenly, C_i = m_i c."""
    mass = heated.last_frame("mass")
    group = heated.last_frame("group")
    in_group = group > 0
    assert in_group.sum() == 2 and (~in_group).sum() == 1
    power = np.where(in_group, HEATED_POWER / in_group.sum(), 0.0)
    return HEATED_T0 + power * t / (mass * HEATED_C)


def test_thermal_fmu_alone_matches_grit_run_and_p_t_over_c(heated):
    fmu = heated.fmus["thermal"]
    slave = Slave(fmu, "thermal")
    h = step_size(slave.md)
    n = count_blocks(slave.vr, "T")
    steps = HEATED_STEPS // HEATED_RATIO
    assert n == 3
    # inputs stay at their start values: no heat, no pairs
    starts = {v.name: v.start for v in slave.md.modelVariables if v.causality == "input"}
    assert float(starts["pair_count"]) == 0.0
    assert all(float(starts[k]) == 0.0 for k in per_particle("heat", n))
    try:
        slave.fmu.setupExperiment(startTime=0.0)
        slave.fmu.enterInitializationMode()
        slave.fmu.exitInitializationMode()
        for k in range(steps):
            slave.fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        temperature = np.array(slave.fmu.getReal(slave.refs(per_particle("T", n))))
        (unit_time,) = slave.fmu.getReal(slave.refs(["time"]))
        slave.close()
    finally:
        slave.close(quiet=True)

    with netCDF4.Dataset(heated.nc) as ds:
        t_nc = float(ds["time"][-1])
        assert len(ds.dimensions["frame"]) == steps * HEATED_RATIO // 100 + 1
        coordinates = np.asarray(ds["coordinates"][:], dtype=float)
    assert np.array_equal(coordinates[0], coordinates[-1]), "nothing moves"
    assert unit_time == pytest.approx(t_nc, rel=RTOL)
    t_nc_temperature = heated.last_frame("temperature")
    report("heated T, FMU2Slave vs grit run", temperature, t_nc_temperature)
    np.testing.assert_allclose(temperature, t_nc_temperature, rtol=RTOL, atol=0.0)

    expected = expected_heating(heated, steps * h)
    rise = temperature - HEATED_T0
    assert rise[:2].min() > 5.0, "the heated pair warms by several kelvin"
    assert temperature[2] == HEATED_T0, "the unheated particle keeps T0 exactly"
    print(f"\nheated ΔT / (P t / C) - 1 = {rise[:2] / (expected[:2] - HEATED_T0) - 1}")
    np.testing.assert_allclose(rise, expected - HEATED_T0, rtol=1e-10, atol=0.0)


def test_thermal_fmu_under_simulate_fmu_matches_grit_run(heated):
    fmu = heated.fmus["thermal"]
    md = fmpy.read_model_description(str(fmu))
    h = step_size(md)
    steps = HEATED_STEPS // HEATED_RATIO
    names = per_particle("T", 3)
    result = fmpy.simulate_fmu(str(fmu), stop_time=steps * h, output_interval=h, output=names)
    assert len(result) == steps + 1
    temperature = np.array([result[n][-1] for n in names])
    t_nc_temperature = heated.last_frame("temperature")
    report("heated T, simulate_fmu vs grit run", temperature, t_nc_temperature)
    np.testing.assert_allclose(temperature, t_nc_temperature, rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(
        temperature - HEATED_T0, expected_heating(heated, steps * h) - HEATED_T0, rtol=1e-10
    )


# ---------------------------------------------------------------- 4. both units, coupled here


def two_way(config: dict) -> bool:
    """As grit decides (src/scene/thermal.rs): expansion or softening on."""
    t = config["thermal"]
    return any(m.get("expansion", 0.0) != 0.0 for m in t.get("material", [])) or bool(
        t.get("solid")
    )


def couple(
    case: Case, copy_temperatures: bool, thermal_log: list | None = None
) -> dict[str, np.ndarray]:
    """The sequential master of docs/coupling.md through FMU2Slave: per
    communication step [k h, (k + 1) h], set the mechanics' T from the thermal
    T (if `copy_temperatures`), step the mechanics, copy heat, radius,
    pair_count and the pair blocks to the thermal inputs of the same names, step
    the thermal unit. Like grit's `Master::initialise`, every connection is also
    exchanged once in initialisation mode. `thermal_log`: a list for the
    thermal unit's messages (see Slave). The result's "statuses" are those of
    the thermal fmi2DoStep calls."""
    mech = Slave(case.fmus["mechanical"], "mechanical")
    therm = Slave(case.fmus["thermal"], "thermal", log=thermal_log)
    try:
        h = step_size(mech.md)
        assert step_size(therm.md) == h
        n = count_blocks(mech.vr, "x")
        p = count_blocks(mech.vr, "pair_i")
        assert count_blocks(therm.vr, "T") == n and count_blocks(therm.vr, "pair_i") == p
        to_thermal = (
            per_particle("heat", n)
            + per_particle("radius", n)
            + ["pair_count"]
            + [
                name
                for block in ("pair_i", "pair_j", "pair_radius", "pair_length")
                for name in per_particle(block, p)
            ]
        )
        m_out, t_in = mech.refs(to_thermal), therm.refs(to_thermal)
        t_out, m_in = therm.refs(per_particle("T", n)), mech.refs(per_particle("T", n))
        heat = mech.refs(per_particle("heat", n))

        c = case.config
        ratio = c["coupling"]["ratio"]
        steps = c["stop"]["steps"] // ratio
        assert c["stop"]["steps"] % c["output"]["every"] == 0, "the last frame is a regular one"

        for u in (mech, therm):
            u.fmu.setupExperiment(startTime=0.0)
            u.fmu.enterInitializationMode()
        therm.fmu.setReal(t_in, mech.fmu.getReal(m_out))
        if copy_temperatures:
            mech.fmu.setReal(m_in, therm.fmu.getReal(t_out))
        for u in (mech, therm):
            u.fmu.exitInitializationMode()

        handed = 0.0
        statuses = []
        for k in range(steps):
            t = k * h
            if copy_temperatures:
                mech.fmu.setReal(m_in, therm.fmu.getReal(t_out))
            mech.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            therm.fmu.setReal(t_in, mech.fmu.getReal(m_out))
            handed += sum(mech.fmu.getReal(heat))
            # FMU2Slave.doStep is this checked call (raising above fmi2Warning)
            # with its status dropped; the status is kept here
            statuses.append(therm.fmu.fmi2DoStep(therm.fmu.component, t, h, fmi2True))
        tally = [name for name in therm.vr if name.startswith("maximum_principle.")]
        result = {
            "temperature": np.array(therm.fmu.getReal(t_out)),
            "x": np.array(mech.fmu.getReal(mech.refs(per_particle("x", n)))),
            "z": np.array(mech.fmu.getReal(mech.refs(per_particle("z", n)))),
            "time": np.array(therm.fmu.getReal(therm.refs(["time"]))),
            "handed": np.array(handed),
            "steps": np.array(steps),
            "h": np.array(h),
            "statuses": np.array(statuses),
            "maximum_principle": dict(zip(tally, therm.fmu.getReal(therm.refs(tally)))),
        }
        mech.close()
        therm.close()
        return result
    finally:
        mech.close(quiet=True)
        therm.close(quiet=True)


@pytest.mark.parametrize(
    "case_name, expect_two_way", [("sliding", False), ("sliding_two_way", True)]
)
def test_coupled_fmus_match_grit_run(request, case_name, expect_two_way):
    case: Case = request.getfixturevalue(case_name)
    assert two_way(case.config) == expect_two_way
    ours = couple(case, copy_temperatures=expect_two_way)

    t_nc = case.last_frame("temperature")
    coordinates = case.last_frame("coordinates")
    with netCDF4.Dataset(case.nc) as ds:
        time_nc = float(ds["time"][-1])
        handed_nc = float(ds["heat_handed_over"][-1])
    assert float(ours["time"][0]) == pytest.approx(time_nc, rel=RTOL)
    assert float(ours["steps"]) * float(ours["h"]) == pytest.approx(time_nc, rel=RTOL)
    assert t_nc.max() > 294.0, "the third body heats up (the comparison is not of a constant)"

    report(f"{case_name}: T, FMPy master vs grit run", ours["temperature"], t_nc)
    np.testing.assert_allclose(ours["temperature"], t_nc, rtol=RTOL, atol=0.0)
    report(
        f"{case_name}: x, z",
        np.concatenate([ours["x"], ours["z"]]),
        np.concatenate([coordinates[:, 0], coordinates[:, 2]]),
    )
    scale = float(np.max(np.abs(coordinates)))  # x near 0 in the periodic box: an atol too
    np.testing.assert_allclose(ours["x"], coordinates[:, 0], rtol=RTOL, atol=RTOL * scale)
    np.testing.assert_allclose(ours["z"], coordinates[:, 2], rtol=RTOL, atol=RTOL * scale)
    assert float(ours["handed"]) == pytest.approx(handed_nc, rel=1e-12)

    if expect_two_way:
        # the T wiring matters: without it the mechanics runs without
        # expansion and the temperatures come out different
        one_way = couple(case, copy_temperatures=False)
        difference = float(np.max(np.abs(one_way["temperature"] - t_nc)))
        print(f"\n{case_name}: without the T copy, max |ΔT| against grit run = {difference:.3g} K")
        assert difference > 1e-3


# ---------------------------------------------------------------- 5. a C importer


@pytest.mark.parametrize("case_name", ["impact", "sliding"])
def test_c_program_drives_the_mechanical_library(request, run_unit, tmp_path, case_name):
    case: Case = request.getfixturevalue(case_name)
    unpacked = tmp_path / "mechanical"
    with zipfile.ZipFile(case.fmus["mechanical"]) as z:
        z.extractall(unpacked)
    md = fmpy.read_model_description(str(unpacked))
    h_text = md.defaultExperiment.stepSize
    h = float(h_text)
    proc = subprocess.run(
        [str(run_unit), str(unpacked), md.guid, h_text],
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,
    )
    print(proc.stdout, proc.stderr)
    assert proc.returncode == 0, (
        f"run_unit failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    )
    out = proc.stdout
    # the wrong GUID was refused through the logger, naming both GUIDs
    assert "wrong GUID: NULL, 1 error message(s)" in out
    assert "log: [wrong_guid] status 3 category logStatusError: fmi2Instantiate: fmuGUID " in out
    assert f"is not this unit's ({md.guid})" in out
    last = [line for line in out.splitlines() if line.startswith("time = ")]
    assert len(last) == 1
    fields = last[0].split()
    t = float(fields[2])
    assert t == pytest.approx(h, rel=RTOL)
    assert float(fields[-1]) == h, "fmi2LastSuccessfulTime = 0 + h"
    if case_name == "impact":
        # h = Δt: one mechanical step, 0 + Δt, exactly
        assert t == h


# ---------------------------------------------------------------- 5. FMU states


def _outputs(slave: Slave) -> np.ndarray:
    """Every variable of the unit (outputs and inputs), as float64."""
    return np.array(slave.fmu.getReal(list(slave.vr.values())), dtype=float)


def _initialised(fmu: Path, name: str) -> Slave:
    s = Slave(fmu, name)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.fmu.exitInitializationMode()
    return s


def _steps(slave: Slave, t0: float, h: float, k: int) -> list[np.ndarray]:
    out = []
    for i in range(k):
        slave.fmu.doStep(currentCommunicationPoint=t0 + i * h, communicationStepSize=h)
        out.append(_outputs(slave))
    return out


@pytest.mark.parametrize("case, unit", [("sliding", "mechanical"), ("heated", "thermal")])
def test_fmu_state_set_back_and_deserialized_redo_the_steps_bit_identically(
    request, case, unit
):
    """fmi2GetFMUstate, do steps, fmi2SetFMUstate, redo them: the same values
    bit for bit; fmi2SerializeFMUstate into a fresh instance
    (fmi2DeSerializeFMUstate + fmi2SetFMUstate): the same again."""
    fmu = request.getfixturevalue(case).fmus[unit]
    a = _initialised(fmu, f"{unit}-a")
    b = None
    try:
        h = step_size(a.md)
        assert a.md.coSimulation.canGetAndSetFMUstate
        assert a.md.coSimulation.canSerializeFMUstate
        _steps(a, 0.0, h, 20)
        state = a.fmu.getFMUstate()
        first = _steps(a, 20 * h, h, 30)
        assert not np.array_equal(first[0], first[-1]), "the unit's values change"
        a.fmu.setFMUstate(state)
        again = _steps(a, 20 * h, h, 30)
        for k, (x, y) in enumerate(zip(first, again)):
            assert np.array_equal(x, y), f"{unit}: step {k} after fmi2SetFMUstate differs"
        # back once more, a new state of the same point, serialized
        a.fmu.setFMUstate(state)
        a.fmu.freeFMUstate(state)
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)
        a.fmu.freeFMUstate(state)
        assert len(blob) > 0
        print(f"\n{unit} FMU state of {case}: {len(blob)} bytes")
        b = _initialised(fmu, f"{unit}-b")
        restored = b.fmu.deSerializeFMUstate(blob)
        b.fmu.setFMUstate(restored)
        b.fmu.freeFMUstate(restored)
        third = _steps(b, 20 * h, h, 30)
        for k, (x, y) in enumerate(zip(first, third)):
            assert np.array_equal(x, y), f"{unit}: step {k} in the fresh instance differs"
        # bytes that are no state: refused with fmi2Error
        with pytest.raises(Exception, match="fmi2DeSerializeFMUstate"):
            b.fmu.deSerializeFMUstate(b"not a state")
    finally:
        a.close(quiet=True)
        if b is not None:
            b.close(quiet=True)


# ---------------------------------------------------------------- 6. a warning from fmi2DoStep


def test_the_oscillation_warning_reaches_an_fmpy_logger_once(hot_bar):
    """Crank–Nicolson far above its monotone limit: the first thermal step
    oscillates. Its fmi2DoStep returns fmi2Warning (FMPy 0.3.32's checked call,
    which FMU2Slave.doStep makes too, raises only above fmi2Warning), the logger gets one message of status
    fmi2Warning, category logStatusWarning, whose text is the in-process run's
    warning line; the later oscillating steps return fmi2OK and are counted in
    the maximum_principle.* outputs. T is still grit run's, bit for bit."""
    assert not two_way(hot_bar.config)
    log: list = []
    ours = couple(hot_bar, copy_temperatures=False, thermal_log=log)
    print(f"\nhot bar: statuses {ours['statuses']}, log {log}")
    assert list(ours["statuses"]) == [fmi2Warning, 0, 0, 0]
    warnings = [m for m in log if m[0] == fmi2Warning]
    assert log == warnings, "nothing but the warning is logged"
    assert len(warnings) == 1
    _, category, message = warnings[0]
    assert category == "logStatusWarning"
    assert message.startswith("thermal step 1 oscillates: ")
    in_process = [line for line in hot_bar.stderr.splitlines() if line.startswith("warning: ")]
    assert in_process == [f"warning: {message}"]
    tally = ours["maximum_principle"]
    assert tally["maximum_principle.steps"] == 4.0
    assert tally["maximum_principle.oscillating_steps"] >= 1.0
    assert tally["maximum_principle.first_oscillating_step"] == 0.0
    assert tally["maximum_principle.worst_reversal"] > 1.0
    t_nc = hot_bar.last_frame("temperature")
    report("hot bar: T, FMPy master vs grit run", ours["temperature"], t_nc)
    np.testing.assert_allclose(ours["temperature"], t_nc, rtol=RTOL, atol=0.0)
