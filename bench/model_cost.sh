#!/usr/bin/env bash
# docs/benchmark.md, "Model only what the scene requires": the current grit
# against commit 4493302 (before the coupling code) on the bed and on that
# commit's column scene, then the physics variants of `grit bench`.
# Rounds alternate the two builds; quote medians of the rounds.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
BASE=4493302
OLD=target/model-cost/$BASE
DATA=${DATA:-../shared/bench/bed32k.data}
ROUNDS=${ROUNDS:-3}
[ -d "$OLD" ] || git worktree add --detach "$OLD" "$BASE"
(cd "$OLD" && cargo build --release -q -p grit)
cargo build --release -q -p grit
old=$OLD/target/release/grit new=target/release/grit
tmp=$(mktemp -d)
for r in $(seq "$ROUNDS"); do
  for t in 1 2; do
    echo "bed round $r, $t threads, before: $($old bench --data "$DATA" --threads "$t" --steps 2000 --repeats 3 | tail -1)"
    echo "bed round $r, $t threads, now:    $($new bench --data "$DATA" --threads "$t" --steps 2000 --repeats 3 | tail -1)"
  done
  for b in old new; do
    exe=${!b}
    /usr/bin/time -f "column round $r, $b: %e s, %M kB" "$exe" run "$OLD/scenarios/column.toml" \
      --out "$tmp/column-$b.nc" --summary "$tmp/column-$b.json" --threads 1 >/dev/null
  done
  cmp -s <(grep -o '"balance": [^,]*' "$tmp/column-old.json") <(grep -o '"balance": [^,]*' "$tmp/column-new.json") \
    && echo "column round $r: same energy balance" || echo "column round $r: energy balance DIFFERS"
  for dt in 1e-4 1e-8; do
    $new bench --data "$DATA" --threads 1 --steps 1000 --warmup 100 --repeats 3 --time-step "$dt" \
      --variant base,frictionless,adhesion,bonded | tail -4 | sed "s/^/variants round $r, dt $dt: /"
  done
done
rm -rf "$tmp"
