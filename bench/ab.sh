#!/usr/bin/env bash
# Two grit builds timed alternately on the reference bed, in one run (issue 12:
# "grit bench speed equal within noise"). Each round runs `grit bench` with the
# old and then the new binary at 1 and 2 threads; quote the medians of the rounds
# and their ratio, never a single figure.
# Usage: bench/ab.sh OLD_GRIT NEW_GRIT [rounds] [data]
set -euo pipefail
old=$1 new=$2
rounds=${3:-5}
data=${4:-$(dirname "$0")/../../shared/bench/bed32k.data}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for r in $(seq "$rounds"); do
  for t in 1 2; do
    for b in old new; do
      exe=${!b}
      rate=$("$exe" bench --data "$data" --threads "$t" --steps 1000 --warmup 200 --repeats 3 \
        | tail -1 | awk '{print $4}')
      echo "$r $t $b $rate" | tee -a "$out"
    done
  done
done
echo "median particle-steps/s over $rounds rounds:"
for t in 1 2; do
  o=$(awk -v t="$t" '$2 == t && $3 == "old" {print $4}' "$out" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
  n=$(awk -v t="$t" '$2 == t && $3 == "new" {print $4}' "$out" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
  awk -v t="$t" -v o="$o" -v n="$n" 'BEGIN {printf "%d thread(s): old %.3e  new %.3e  new/old %.3f\n", t, o, n, n / o}'
done
