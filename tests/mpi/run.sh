#!/usr/bin/env bash
# The exchange layer over MPI: builds mechanical/examples/mpi_exchange.rs
# with the `mpi` feature and runs it on 2, 3 and 4 ranks (3 and 4
# oversubscribed on a 2-core machine). Fails if any run fails or hangs.
# Needs an MPI (mpirun, libopenmpi-dev) and libclang (`make deps` installs them).
set -euo pipefail
cd "$(dirname "$0")/../.."

CARGO=${CARGO:-cargo}
TIMEOUT=${MPI_TIMEOUT:-120}
start=$(date +%s)
$CARGO build --release --quiet -p grit-mechanical --features mpi --example mpi_exchange
bin=${CARGO_TARGET_DIR:-target}/release/examples/mpi_exchange
built=$(date +%s)

root=()
[ "$(id -u)" = 0 ] && root=(--allow-run-as-root)

status=0
for ranks in 2 3 4; do
  extra=()
  [ "$ranks" -gt "$(nproc)" ] && extra=(--oversubscribe)
  if ! timeout "$TIMEOUT" mpirun "${root[@]}" "${extra[@]}" -np "$ranks" "$bin"; then
    echo "mpi: the run on $ranks ranks failed" >&2
    status=1
  fi
done
echo "mpi: build $((built - start)) s, runs $(($(date +%s) - built)) s"
exit $status
