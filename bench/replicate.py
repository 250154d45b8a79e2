#!/usr/bin/env python3
"""Writes the bed of a LAMMPS data file (atom_style sphere) repeated RX x RY
times in x and y, as LAMMPS's `replicate RX RY 1` and `grit bench --replicate
RX,RY` make it (image (ix, iy) shifted by (ix Lx, iy Ly), x fastest, ids
renumbered in that order). For LIGGGHTS 3.8, whose `replicate` refuses this
bed. Usage: replicate.py IN RX RY > OUT"""
import sys

path, rx, ry = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
lines = open(path).read().splitlines()
box, atoms, start = {}, [], None
for k, line in enumerate(lines):
    w = line.split()
    if len(w) == 4 and w[2] in ("xlo", "ylo", "zlo"):
        box[w[2][0]] = (float(w[0]), float(w[1]))
    if w[:1] == ["Atoms"]:
        start = k + 1
        continue
    if start is not None and k > start and w:
        if w[0][0].isalpha():
            break
        atoms.append(w)
lx = box["x"][1] - box["x"][0]
ly = box["y"][1] - box["y"][0]
out = [lines[0] + f" (replicated {rx} x {ry})", "", f"{len(atoms) * rx * ry} atoms", "2 atom types", ""]
out.append(f"{box['x'][0]} {box['x'][0] + rx * lx} xlo xhi")
out.append(f"{box['y'][0]} {box['y'][0] + ry * ly} ylo yhi")
out.append(f"{box['z'][0]} {box['z'][1]} zlo zhi")
out += ["", "Atoms", ""]
n = 0
for iy in range(ry):
    for ix in range(rx):
        for w in atoms:
            n += 1
            x = float(w[4]) + ix * lx
            y = float(w[5]) + iy * ly
            out.append(f"{n} {w[1]} {w[2]} {w[3]} {x!r} {y!r} {w[6]}")
print("\n".join(out))
