#!/usr/bin/env python3
"""Hash the NetCDF variables of every shipped scene's reduced variant.

Usage: scene_hashes.py GRIT_BINARY OUT_DIR [--threads N]

Each scenarios/*.toml is copied with `steps = 2000` added to [stop] and
`every = 400` in [output] (a multiple of every coupling ratio of the shipped
scenes), run with GRIT_BINARY, and each variable of its trajectory (data only;
the attributes hold the program version) is hashed with SHA-256 over its raw
bytes. The coupled sliding contact runs a second time through the shared
units (--units shared). Prints one line per scene: the combined hash and the
number of frames; with -v, one line per variable.

Used to show that a change leaves every shipped scene's trajectory bit-identical
(issue 12): run it with the old and the new binary and compare the output.
"""
import hashlib
import pathlib
import re
import subprocess
import sys

import netCDF4
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
STEPS, EVERY = 2000, 400


def reduced(text: str) -> str:
    if re.search(r"^\[stop\]\s*$", text, flags=re.M):
        text = re.sub(r"^\[stop\]\s*$", f"[stop]\nsteps = {STEPS}", text, count=1, flags=re.M)
    else:
        # a scene of stages may leave [stop] out: the run-wide limit, at the end
        text += f"\n[stop]\nsteps = {STEPS}\n"
    if re.search(r"^every\s*=", text, flags=re.M):
        text = re.sub(r"^every\s*=.*$", f"every = {EVERY}", text, count=1, flags=re.M)
    else:
        text = re.sub(r"^\[output\]\s*$", f"[output]\nevery = {EVERY}", text, count=1, flags=re.M)
    return text


def hash_file(path: pathlib.Path):
    per_var = {}
    with netCDF4.Dataset(path) as ds:
        frames = len(ds.dimensions["frame"])
        for name in sorted(ds.variables):
            v = ds.variables[name]
            v.set_auto_mask(False)
            data = np.ascontiguousarray(v[:])
            per_var[name] = hashlib.sha256(data.tobytes()).hexdigest()[:16]
    total = hashlib.sha256("".join(f"{k}={v};" for k, v in per_var.items()).encode()).hexdigest()[:16]
    return total, frames, per_var


def main() -> int:
    args = sys.argv[1:]
    verbose = "-v" in args
    args = [a for a in args if a != "-v"]
    threads = "2"
    if "--threads" in args:
        k = args.index("--threads")
        threads = args[k + 1]
        del args[k : k + 2]
    grit, out = pathlib.Path(args[0]).resolve(), pathlib.Path(args[1])
    out.mkdir(parents=True, exist_ok=True)
    runs = []
    for scene in sorted((ROOT / "scenarios").glob("*.toml")):
        text = reduced(scene.read_text())
        copy = out / scene.name
        copy.write_text(text)
        runs.append((scene.stem, copy, []))
        # the shared units have no thermal continuation and one stage (grit
        # refuses both)
        staged = re.search(r"^\[\[stage\]\]", text, flags=re.M)
        if "[thermal]" in text and "continuation_window" not in text and not staged:
            runs.append((scene.stem + "+shared", copy, ["--units", "shared"]))
    for name, copy, extra in runs:
        nc = out / f"{name}.nc"
        cmd = [str(grit), "run", str(copy), "--out", str(nc), "--summary", str(out / f"{name}.json"),
               "--threads", threads, *extra]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(f"{name:32s} FAILED: {r.stderr.strip().splitlines()[-1:]}")
            continue
        total, frames, per_var = hash_file(nc)
        print(f"{name:32s} {total}  {frames} frames")
        if verbose:
            for k, v in per_var.items():
                print(f"    {k:28s} {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
