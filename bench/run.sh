#!/usr/bin/env bash
# Times grit and LAMMPS on the reference bed of shared/bench/ (32,000 settled
# spheres), one after the other, on 1 and 2 cores. Needs LAMMPS (Debian package
# `lammps`, installed here if missing) and grit built in release mode.
# Usage: bench/run.sh [path/to/bed32k.data] [steps]
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/bench/bed32k.data}
steps=${2:-2000}
data=$(realpath "$data")
if ! command -v lmp >/dev/null; then
  SUDO=$([ "$(id -u)" = 0 ] || echo sudo)
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps openmpi-bin >/dev/null
fi
cargo build --release -p grit >/dev/null 2>&1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "== grit"
target/release/grit bench --data "$data" --threads 1,2 --steps "$steps" --warmup 200 --repeats 3
echo "== LAMMPS (Debian package $(dpkg-query -W -f="\${Version}" lammps 2>/dev/null || echo "?"))"
for np in 1 2; do
  for k in 1 2 3; do
    (cd "$work" && mpirun --allow-run-as-root --oversubscribe -np "$np" lmp -in "$OLDPWD/bench/in.bed.lmp" \
      -var nsteps "$steps" -var data "$data" -log none -screen "$work/screen.$np.$k" >/dev/null)
    loop=$(grep 'Loop time' "$work/screen.$np.$k" | tail -1 | awk '{print $4}')
    echo "$np $loop"
  done | sort -k2 -g | awk -v s="$steps" -v n=32000 'NR==2 {printf "%7d ranks  %.3e particle-steps/s (median of 3)  %.3e per rank\n", $1, n*s/$2, n*s/$2/$1}'
done
