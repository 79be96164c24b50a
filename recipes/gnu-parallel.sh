#!/usr/bin/env bash
# One rngharness run spread over GNU parallel job slots — this machine's cores, or the hosts of
# --sshlogin — then merged into one report.
#
#   recipes/gnu-parallel.sh SHARDS OUTDIR RUN-ARGUMENTS…
#
#   recipes/gnu-parallel.sh 2 out --profile standard             # 2 shards on local cores
#   SSHLOGIN=4/alpha,4/beta recipes/gnu-parallel.sh 8 out --profile deep xoshiro256++
#
# Shard i runs `rngharness run RUN-ARGUMENTS… --shard i/SHARDS --jobs 1` and writes
# OUTDIR/shard-i.json; `rngharness merge` then writes OUTDIR/merged.json and exits with the
# merged run's status (0 pass, 1 a check failed, 2 the harness could not do its job).
#
# Environment:
#   RNGHARNESS  the binary (default: rngharness on PATH; on remote hosts, on their PATH)
#   THREADS     threads per shard (default 1: one shard per job slot)
#   SSHLOGIN    GNU parallel's --sshlogin list; each shard runs in a scratch directory on its
#               host and its report is brought back (--return) and removed there (--cleanup).
#               A file: source must be at the same path on every host.
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n '2,10p' "$0" >&2
  exit 2
fi
shards=$1
out=$2
shift 2
bin=${RNGHARNESS:-rngharness}
mkdir -p "$out"
cd "$out"
remote=()
if [ -n "${SSHLOGIN:-}" ]; then
  remote=(--sshlogin "$SSHLOGIN" --workdir ... --return 'shard-{}.json' --cleanup)
fi
# A shard exits 0 unless it could not do its job, so --halt stops the run at the first shard
# that could not; the verdicts are merge's.
parallel --will-cite --halt now,fail=1 "${remote[@]}" \
  "$bin" run "$@" --jobs "${THREADS:-1}" --shard "{}/$shards" --json 'shard-{}.json' -q \
  ::: $(seq 0 $((shards - 1)))
shard_files=()
for i in $(seq 0 $((shards - 1))); do shard_files+=("shard-$i.json"); done
exec "$bin" merge "${shard_files[@]}" --json merged.json
