#!/usr/bin/env bash
# The Slurm end-to-end test: runs deploy/slurm/e2e-sweep.json as 4 array tasks plus the collect
# job on the local one-node cluster, runs the same sweep locally, and checks that the two
# results.csv hold the same 8 rows, bit for bit in every column but wall_s.
#
#   deploy/slurm/e2e.sh
#
# Builds nothing: PATWIN (default target/release/patwin of this checkout) must exist. Starts the
# local cluster when it is not running, and then stops it on exit. The temporary directory is
# removed on success and kept (and named) on failure. E2E_SWEEP, E2E_CASES (8) and E2E_TIMEOUT
# (seconds for the Slurm run, 900) override the defaults.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
PATWIN=${PATWIN:-$ROOT/target/release/patwin}
SWEEP=${E2E_SWEEP:-$HERE/e2e-sweep.json}
CASES=${E2E_CASES:-8}
TASKS=4
die() { echo "e2e: FAILED: $*" >&2; exit 1; }

[[ -x $PATWIN ]] || die "no patwin binary at $PATWIN (cargo build --release, or set PATWIN)"
[[ -f $SWEEP ]] || die "no sweep file $SWEEP"
"$PATWIN" sweep --help >/dev/null 2>&1 || die "$PATWIN has no sweep command (rebuild it)"
command -v python3 >/dev/null || die "python3 is needed for the comparison"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/patwin-e2e.XXXXXX")
started=0 ok=0
cleanup() {
    if ((started)); then "$HERE/local-cluster.sh" stop || true; fi
    if ((ok)); then rm -rf "$tmp"; else echo "e2e: outputs kept in $tmp" >&2; fi
}
trap cleanup EXIT

"$HERE/local-cluster.sh" status >/dev/null 2>&1 || started=1
# start prints the export SLURM_CONF=... line (also when the cluster is already up).
eval "$("$HERE/local-cluster.sh" start)"

echo "e2e: Slurm run: $TASKS array tasks of $SWEEP" >&2
PATWIN=$PATWIN "$HERE/submit.sh" --wait --timeout "${E2E_TIMEOUT:-900}" "$SWEEP" "$tmp/slurm" "$TASKS" >&2 ||
    die "the Slurm run failed (logs in $tmp/slurm/slurm)"
shards=$(compgen -G "$tmp/slurm/shard-*-of-$TASKS" | wc -l)
((shards == TASKS)) || die "expected $TASKS shard directories in $tmp/slurm, found $shards"

echo "e2e: local run" >&2
mkdir -p "$tmp/local"
"$PATWIN" sweep "$SWEEP" --out "$tmp/local" --quiet || die "the local sweep failed"

python3 - "$tmp/slurm/results.csv" "$tmp/local/results.csv" "$CASES" <<'EOF' || die "the Slurm and local results.csv do not match"
import csv, sys

slurm_path, local_path, cases = sys.argv[1], sys.argv[2], int(sys.argv[3])

def load(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"e2e: {path} is empty")
    return rows[0], rows[1:]

slurm_head, slurm = load(slurm_path)
local_head, local = load(local_path)
if slurm_head != local_head:
    sys.exit(f"e2e: headers differ:\n  slurm: {slurm_head}\n  local: {local_head}")
if "wall_s" not in slurm_head:
    sys.exit(f"e2e: no wall_s column in {slurm_head}")
skip = slurm_head.index("wall_s")
for name, rows in (("slurm", slurm), ("local", local)):
    if len(rows) != cases:
        sys.exit(f"e2e: the {name} results.csv has {len(rows)} rows, not {cases}")
for i, (s, l) in enumerate(zip(slurm, local), start=1):
    if len(s) != len(l):
        sys.exit(f"e2e: row {i} has {len(s)} fields from slurm, {len(l)} locally")
    for j, (a, b) in enumerate(zip(s, l)):
        if j != skip and a != b:
            sys.exit(f"e2e: first difference: data row {i}, column {slurm_head[j]}: slurm {a!r}, local {b!r}")
EOF

ok=1
echo "e2e: OK: $CASES cases on Slurm ($TASKS array tasks + collect) match the local sweep in every column but wall_s"
