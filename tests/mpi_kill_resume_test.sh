#!/usr/bin/env bash
# A Monte Carlo rank killed mid-study: `mpirun -np 2` runs problems/examples/montecarlo_nesc.yaml;
# once rank 1 has logged some samples it is killed with SIGKILL (no handler runs, as when a
# node dies). mpirun must then end the job with a failure status and no study table; a
# `--resume` in one process completes the study, and its samples.csv and statistics.json
# must be byte-identical to those of an uninterrupted run.
# Usage: tests/mpi_kill_resume_test.sh SEPSIM
# Exit status 0 passed, 1 failed, 77 skipped (no mpirun).
set -euo pipefail
cd "$(dirname "$0")/.."
sepsim=$1
skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; exit 1; }
command -v mpirun >/dev/null || skip "no mpirun (scripts/setup.sh installs openmpi-bin)"
work=$(mktemp -d)
mpirun_pid=
cleanup() {
  [ -n "$mpirun_pid" ] && kill -9 "$mpirun_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
study=problems/examples/montecarlo_nesc.yaml
samples=4000  # ≈ 1.3 ms each: rank 1 runs for about 2.5 s and is killed after its first 20 or more

"$sepsim" montecarlo "$study" --samples $samples --threads 2 --out "$work/one" >"$work/one.log" 2>&1 ||
  { cat "$work/one.log"; fail "the uninterrupted run failed"; }

mpirun --allow-run-as-root --oversubscribe -np 2 \
  "$sepsim" montecarlo "$study" --samples $samples --threads 1 --out "$work/mpi" >"$work/mpi.log" 2>&1 &
mpirun_pid=$!

# Rank 1's process: the sepsim whose environment says OMPI_COMM_WORLD_RANK=1.
rank1=
log="$work/mpi/samples.rank1.log"
for _ in $(seq 1 3000); do  # at most 60 s
  if [ -z "$rank1" ]; then
    for pid in $(pgrep -f "montecarlo $study --samples $samples --threads 1 --out $work/mpi" || true); do
      if tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1'; then
        rank1=$pid
      fi
    done
  fi
  # the header and at least 20 records
  if [ -n "$rank1" ] && [ -f "$log" ] && [ "$(wc -l <"$log")" -ge 21 ]; then break; fi
  kill -0 "$mpirun_pid" 2>/dev/null || break
  sleep 0.02
done
[ -n "$rank1" ] || { cat "$work/mpi.log"; fail "rank 1 was not found"; }
kill -0 "$mpirun_pid" 2>/dev/null || { cat "$work/mpi.log"; fail "the job ended before rank 1 could be killed (make the study longer)"; }
logged=$(wc -l <"$log")
kill -9 "$rank1"

status=0
for _ in $(seq 1 600); do  # mpirun must end the job by itself (at most 60 s)
  kill -0 "$mpirun_pid" 2>/dev/null || break
  sleep 0.1
done
if kill -0 "$mpirun_pid" 2>/dev/null; then fail "mpirun did not end the job after rank 1 was killed"; fi
wait "$mpirun_pid" || status=$?
mpirun_pid=
[ "$status" -ne 0 ] || fail "mpirun reported success although rank 1 was killed"
[ ! -e "$work/mpi/samples.csv" ] || fail "a killed study left a samples.csv"
[ ! -e "$work/mpi/statistics.json" ] || fail "a killed study left a statistics.json"
echo "rank 1 killed after $((logged - 1)) logged samples; mpirun exited with status $status"

"$sepsim" montecarlo "$study" --samples $samples --threads 2 --resume --out "$work/mpi" >"$work/resume.log" 2>&1 ||
  { cat "$work/resume.log"; fail "the resume failed"; }
found=$(sed -n 's/.*(\([0-9]*\) found done.*/\1/p' "$work/resume.log" | head -1)
[ -n "$found" ] && [ "$found" -gt 0 ] || { cat "$work/resume.log"; fail "the resume found no samples done: it ran the study again"; }
cmp "$work/one/samples.csv" "$work/mpi/samples.csv" || fail "samples.csv after the resume differs from the uninterrupted run"
cmp "$work/one/statistics.json" "$work/mpi/statistics.json" || fail "statistics.json after the resume differs"
echo "resumed with $found samples found done: samples.csv and statistics.json byte-identical to the uninterrupted run"
