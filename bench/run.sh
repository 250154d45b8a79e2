#!/usr/bin/env bash
# Times grit, LAMMPS and LIGGGHTS on the reference bed of shared/bench/
# (32,000 settled spheres; replicated RX × RY times in x and y when asked), one
# after the other, on 1 and 2 cores, and reports each one's peak memory (RSS).
# Needs LAMMPS and LIGGGHTS (Debian packages `lammps`, `liggghts`, installed
# here if missing) and grit built in release mode.
# Usage: bench/run.sh [path/to/bed32k.data] [steps] [RX RY]
#   e.g. bench/run.sh ../shared/bench/bed32k.data 500 4 2   (the 256k bed)
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/bench/bed32k.data}
steps=${2:-2000}
rx=${3:-1}
ry=${4:-1}
data=$(realpath "$data")
n=$((32000 * rx * ry))
if ! command -v lmp >/dev/null || ! command -v liggghts >/dev/null; then
  SUDO=$([ "$(id -u)" = 0 ] || echo sudo)
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps liggghts openmpi-bin >/dev/null
fi
cargo build --release -p grit >/dev/null 2>&1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ $((rx * ry)) -gt 1 ]; then
  # one replicated file for all three (LIGGGHTS 3.8's replicate refuses this bed)
  python3 bench/replicate.py "$data" "$rx" "$ry" > "$work/bed.data"
  data=$work/bed.data
fi
echo "== machine"
target/release/grit bench --threads 1,2 --bandwidth
echo "== grit ($n spheres)"
/usr/bin/time -f "%M" -o "$work/grit.rss" target/release/grit bench --data "$data" \
  --threads 1,2 --steps "$steps" --warmup 200 --repeats 3
echo "   peak RSS $(awk '{printf "%.1f MB", $1/1024}' "$work/grit.rss") (the whole process, both thread counts)"
# peer NAME COMMAND INPUT [extra -var pairs]: three runs per rank count, the median Loop time
peer() {
  local name=$1 cmd=$2 input=$3
  shift 3
  for np in 1 2; do
    for k in 1 2 3; do
      (cd "$work" && /usr/bin/time -f "%M" -o "$work/rss.$np.$k" \
        mpirun --allow-run-as-root --oversubscribe -np "$np" "$cmd" -in "$input" \
        -var nsteps "$steps" -var data "$data" "$@" \
        -log none -screen "$work/screen.$np.$k" >/dev/null)
      loop=$(grep 'Loop time' "$work/screen.$np.$k" | tail -1 | awk '{print $4}')
      echo "$np $loop $(cat "$work/rss.$np.$k")"
    done | sort -k2 -g | awk -v s="$steps" -v n="$n" -v name="$name" 'NR==2 {printf "%-22s %d ranks  %.3e particle-steps/s (median of 3)  %.3e per rank  peak RSS %.1f MB (largest process)\n", name, $1, n*s/$2, n*s/$2/$1, $3/1024}'
  done
}
echo "== LAMMPS (Debian package $(dpkg-query -W -f="\${Version}" lammps 2>/dev/null || echo "?"))"
peer LAMMPS lmp "$PWD/bench/in.bed.lmp"
echo "== LIGGGHTS (Debian package $(dpkg-query -W -f="\${Version}" liggghts 2>/dev/null || echo "?"))"
peer LIGGGHTS liggghts "$PWD/bench/liggghts/in.bed"
peer "LIGGGHTS + heat/gran" liggghts "$PWD/bench/liggghts/in.bed" -var heat 1
