#!/usr/bin/env python3
"""The two-sphere Hertz impact in LIGGGHTS and in grit, side by side.

Usage: run.py [GRIT_BINARY]   (default: target/release/grit)

For each restitution e, runs `liggghts -in in.impact_hertz` (hertz/history,
no friction) and `grit run` on scenarios/impact_hertz.toml with the same
E, ν, e, R, ρ, v and the same time step, and prints the restitution and the
contact duration of each against the analytic Hertz values (and LIGGGHTS's
with `limitForce on`, the normal force clipped at zero): the duration
2.868 (m*²/(R* E*² v))^{1/5} × τ(e)/τ(1), τ the duration of the
dimensionless impact (docs/mechanics.md), and e itself. Not part of the test
suite: it needs the Debian package `liggghts`.
"""
import math
import pathlib
import re
import subprocess
import sys
import tempfile

import netCDF4
import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
E, NU, R, RHO, V = 2.0e11, 0.3, 1.0e-3, 7800.0, 1.0
RESTITUTIONS = [0.3, 0.5, 0.7, 0.9, 1.0]


def dimensionless_duration(e, h=2e-4):
    """Duration of ξ'' = −ξ^{3/2} − √5 β ξ^{1/4} ξ' (RK4), β = −ln e/√(ln²e + π²)."""
    l = math.log(e)
    g = math.sqrt(5.0) * (-l / math.sqrt(l * l + math.pi**2))

    def acc(x, v):
        x = max(x, 0.0)
        return -x**1.5 - g * x**0.25 * v

    x, v, t = 0.0, 1.0, 0.0
    while True:
        k1 = (v, acc(x, v))
        k2 = (v + 0.5 * h * k1[1], acc(x + 0.5 * h * k1[0], v + 0.5 * h * k1[1]))
        k3 = (v + 0.5 * h * k2[1], acc(x + 0.5 * h * k2[0], v + 0.5 * h * k2[1]))
        k4 = (v + h * k3[1], acc(x + h * k3[0], v + h * k3[1]))
        xn = x + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        vn = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        t += h
        if xn < 0 and t > 10 * h:
            return t - h + h * x / (x - xn)
        x, v = xn, vn


def analytic(e):
    m = RHO * 4 / 3 * math.pi * R**3 / 2
    r = R / 2
    es = E / (2 * (1 - NU * NU))
    tc = 2.868 * (m * m / (r * es * es * V)) ** 0.2
    return tc * dimensionless_duration(e) / dimensionless_duration(1.0)


def contact(t, gap, vrel):
    """Restitution and contact duration from a gap series (crossings interpolated)."""
    inside = np.nonzero(gap < 0)[0]
    a, b = inside[0], inside[-1]
    start = t[a - 1] + (t[a] - t[a - 1]) * gap[a - 1] / (gap[a - 1] - gap[a])
    end = t[b] + (t[b + 1] - t[b]) * gap[b] / (gap[b] - gap[b + 1])
    return vrel[-1] / V, end - start


def liggghts(e, dt, steps, work, limit="off"):
    cmd = ["liggghts", "-in", str(HERE / "in.impact_hertz"), "-log", str(work / "log.impact"),
           "-echo", "none", "-screen", "none", "-var", "limit", limit,
           "-var", "e", repr(e), "-var", "dt", repr(dt), "-var", "n", str(steps)]
    subprocess.run(cmd, check=True, cwd=work)
    text = (work / "log.impact").read_text()
    version = re.search(r"LIGGGHTS \(([^)]*)\)", text)
    rows = [l.split() for l in text.splitlines() if re.match(r"^\s*\d+\s+[-0-9.e]+\s+[-0-9.e]+\s+[-0-9.e]+\s*$", l)]
    data = np.array(rows, dtype=float)
    return contact(data[:, 1], data[:, 2], data[:, 3]), version.group(1) if version else "?"


def grit(binary, e, dt, work):
    scene = (ROOT / "scenarios" / "impact_hertz.toml").read_text()
    scene = re.sub(r"^restitution = .*$", f"restitution = {e!r}", scene, flags=re.M)
    scene = re.sub(r"^step_fraction = .*$", f"step = {dt!r}", scene, flags=re.M)
    scene = re.sub(r"^every = .*$", "every = 1", scene, flags=re.M)
    path = work / f"impact_{e}.toml"
    path.write_text(scene)
    out = work / f"impact_{e}.nc"
    subprocess.run([binary, "run", str(path), "--out", str(out), "--summary", str(work / "s.json")],
                   check=True, capture_output=True)
    with netCDF4.Dataset(out) as ds:
        t = ds["time"][:]
        x = ds["coordinates"][:, :, 0]
        vx = ds["velocities"][:, :, 0]
        r = ds["radius"][0, :]
    return contact(t, x[:, 1] - x[:, 0] - r[0] - r[1], vx[:, 1] - vx[:, 0])


def grit_step(binary, work):
    out = subprocess.run([binary, "check", str(ROOT / "scenarios" / "impact_hertz.toml")],
                         check=True, capture_output=True, text=True).stdout
    return float(re.search(r"time step\s+([0-9.e+-]+) s", out).group(1))


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target" / "release" / "grit")
    with tempfile.TemporaryDirectory() as d:
        work = pathlib.Path(d)
        dt = grit_step(binary, work)
        steps = int(round(4.0e-5 / dt))
        print(f"E = {E:g} Pa, ν = {NU}, R = {R:g} m, ρ = {RHO:g} kg/m³, v = {V:g} m/s, Δt = {dt:.5g} s (both)")
        print("| e | LIGGGHTS e | grit e | Hertz t_c (µs) | LIGGGHTS t_c | grit t_c "
              "| grit − LIGGGHTS (e, t_c) | LIGGGHTS limitForce on: e, t_c |")
        print("|---|---|---|---|---|---|---|---|")
        version = "?"
        for e in RESTITUTIONS:
            (le, lt), version = liggghts(e, dt, steps, work)
            ge, gt = grit(binary, e, dt, work)
            (ce, ct), _ = liggghts(e, dt, steps, work, limit="on")
            tc = analytic(e)
            print(f"| {e} | {le:.4f} ({100 * (le / e - 1):+.2f} %) | {ge:.4f} ({100 * (ge / e - 1):+.2f} %) "
                  f"| {tc * 1e6:.4f} | {lt * 1e6:.4f} ({100 * (lt / tc - 1):+.2f} %) "
                  f"| {gt * 1e6:.4f} ({100 * (gt / tc - 1):+.2f} %) | {ge - le:.1e}, {(gt - lt) / lt:.1e} "
                  f"| {ce:.4f} ({100 * (ce / e - 1):+.1f} %), {ct * 1e6:.4f} |")
        print(f"LIGGGHTS version: {version}")


if __name__ == "__main__":
    main()
