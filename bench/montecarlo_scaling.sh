#!/usr/bin/env bash
# Monte Carlo scaling on one machine: the same study on 1 and 2 threads and on
# 1 and 2 MPI ranks (OpenMPI's mpirun), wall time of each, efficiency = t(1) / (2 t(2)), and
# a byte comparison of the four samples.csv (they must be identical). Run it on an otherwise
# idle machine: with other jobs on the cores the efficiency measures the load, not us.
#
# Usage: bench/montecarlo_scaling.sh [STUDY.yaml] [SAMPLES]
#   default: problems/examples/montecarlo_shuttle.yaml, 200 samples
set -euo pipefail
cd "$(dirname "$0")/.."
study="${1:-problems/examples/montecarlo_shuttle.yaml}"
samples="${2:-200}"
sepsim="${SEPSIM:-build/release/cli/sepsim}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# --bind-to none: OpenMPI pins ≤ 2 ranks to cores by default, and a pinned rank ran 30–50 %
# slower on the 2-vCPU machines (1,000 samples: 5.6 s user pinned, 3.8 s not, 4.4 s plain).
mpi=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)

wall() {  # wall time [s] of a command, its output discarded
  local start end
  start=$(date +%s.%N)
  "$@" > /dev/null 2>&1
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { print b - a }'
}

echo "study $study, $samples samples, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
t1=$(wall "$sepsim" montecarlo "$study" --samples "$samples" --threads 1 --out "$out/t1")
t2=$(wall "$sepsim" montecarlo "$study" --samples "$samples" --threads 2 --out "$out/t2")
if command -v mpirun > /dev/null; then
  # --threads 1: one rank alone would otherwise take every core (the default of -np 1).
  r1=$(wall "${mpi[@]}" -np 1 "$sepsim" montecarlo "$study" --samples "$samples" --threads 1 --out "$out/r1")
  r2=$(wall "${mpi[@]}" -np 2 "$sepsim" montecarlo "$study" --samples "$samples" --threads 1 --out "$out/r2")
else
  r1=nan r2=nan
  echo "mpirun not found: ranks skipped"
fi
printf '%-10s %10s %14s\n' run "wall [s]" "samples/s"
for k in t1 t2 r1 r2; do
  t=${!k}
  [ "$t" = nan ] && continue
  printf '%-10s %10.2f %14.1f\n' "$k" "$t" "$(awk -v n="$samples" -v t="$t" 'BEGIN { print n / t }')"
done
printf 'efficiency 2 threads: %.3f\n' "$(awk -v a="$t1" -v b="$t2" 'BEGIN { print a / (2 * b) }')"
[ "$r1" != nan ] && printf 'efficiency 2 ranks:   %.3f\n' "$(awk -v a="$r1" -v b="$r2" 'BEGIN { print a / (2 * b) }')"
for k in t2 r1 r2; do
  [ -f "$out/$k/samples.csv" ] || continue
  if cmp -s "$out/t1/samples.csv" "$out/$k/samples.csv"; then
    echo "samples.csv of $k: identical to t1"
  else
    echo "samples.csv of $k: DIFFERS from t1"
    exit 1
  fi
done
echo "load at the end $(cut -d' ' -f1-3 /proc/loadavg)"
