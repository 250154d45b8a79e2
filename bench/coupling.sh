#!/usr/bin/env bash
# The cost of coupling (issue 17, goal 2): the sliding scene
# (scenarios/sliding_steel.toml without its thermal continuation, so that
# every run has the same steps) run mechanics-only, coupled at n = 10 and
# coupled at n = 100, in alternating rounds on one thread. Prints each run's
# wall seconds, then the medians, the ratio of the medians and the range of
# the per-round ratios; quote those, never one run (docs/coupling.md).
# Usage: bench/coupling.sh [GRIT] [rounds] [end_time s]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
grit=${1:-$here/../target/release/grit}
rounds=${2:-7}
end=${3:-0.002}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scene=$here/../scenarios/sliding_steel.toml
# coupled n = 10: the shipped scene, stopped at `end`, no continuation
sed -e "s/^end_time = .*/end_time = $end/" \
    -e '/^continuation_window/d' -e '/^continuation_tolerance/d' "$scene" > "$work/c10.toml"
sed -e 's/^ratio = 10$/ratio = 100/' "$work/c10.toml" > "$work/c100.toml"
# mechanics only: the same scene before [thermal], the joints without a conductivity
sed -e '/^\[thermal\]/,$d' -e 's/, conductivity = [0-9.e+-]*//' "$work/c10.toml" > "$work/m.toml"
grep -q '^ratio = 100$' "$work/c100.toml" || { echo "coupling.sh: no 'ratio = 10' in $scene" >&2; exit 1; }
for r in $(seq "$rounds"); do
  for s in m c10 c100; do
    "$grit" run "$work/$s.toml" --threads 1 --out "$work/$s.nc" --summary "$work/$s.json" > /dev/null
    t=$(python3 -c "import json; print(json.load(open('$work/$s.json'))['wall_seconds'])")
    echo "$r $s $t" | tee -a "$work/times"
  done
done
python3 - "$work/times" <<'EOF'
import statistics, sys
t = {}
for line in open(sys.argv[1]):
    r, s, w = line.split()
    t[(int(r), s)] = float(w)
rounds = sorted({r for r, _ in t})
med = {s: statistics.median(t[(r, s)] for r in rounds) for s in ("m", "c10", "c100")}
print(f"medians over {len(rounds)} rounds: mechanics only {med['m']:.2f} s, "
      f"n = 10 {med['c10']:.2f} s, n = 100 {med['c100']:.2f} s")
for s in ("c10", "c100"):
    ratios = [t[(r, s)] / t[(r, "m")] for r in rounds]
    print(f"{s} / mechanics: ratio of medians {med[s] / med['m']:.3f}, "
          f"median of round ratios {statistics.median(ratios):.3f} "
          f"(range {min(ratios):.2f}-{max(ratios):.2f})")
EOF
