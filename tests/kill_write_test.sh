#!/usr/bin/env bash
# Runs killed with SIGKILL at random moments, mostly while they write their outputs, must
# leave each output file either whole or absent: never a truncated history.csv,
# summary.json, samples.csv or statistics.json. Every file they leave is compared with
# the one of an uninterrupted run: byte for byte (summary.json without its wall_time_s,
# the one figure that is not reproducible). Only the temporary files (NAME.tmp, renamed
# into place when complete) may be left in a state of their own.
#
# * `sepsim run` of problems/examples/simple_hinge.yaml with a 1 ms output interval
#   (3,000 history rows, ≈ 2.5 MB: writing is a good part of the run) into a folder that
#   holds the previous complete outputs (summary.json, the mark of a finished run, is
#   removed when a run starts and written last: it may be missing, never partial);
# * `sepsim montecarlo` of problems/examples/montecarlo_nesc.yaml into a fresh folder, then
#   `--resume` of the killed study (it must complete it with the same tables), and
#   `--resume` of a complete study (which writes the tables again) killed over the
#   previous complete tables.
# The kill delays are drawn (seeded: the same ones on every run of the test) between 30 %
# and 110 % of the uninterrupted run's wall time, so most land in the writing phase
# and some after the end. About 10 s of wall time in all, 2 s of CPU.
# Usage: tests/kill_write_test.sh SEPSIM
set -euo pipefail
cd "$(dirname "$0")/.."
sepsim=$1
fail() { echo "FAILED: $*"; exit 1; }
work=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill -9 "$pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
RANDOM=20261222  # the delays are the same on every run

now() { date +%s.%N; }
# Runs the command in the background, kills it after $1 seconds (unless it ended).
kill_after() {
  local delay=$1
  shift
  "$@" >/dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  pid=
}
# A delay between 30 % and 110 % of $1 seconds.
draw_delay() { awk -v t="$1" -v r="$RANDOM" 'BEGIN { printf "%.4f", t * (0.3 + 0.8 * r / 32767) }'; }
without_wall_time() { grep -v '"wall_time_s"' "$1"; }
# Every file of folder $1 is the reference's of $2 (or a temporary file).
check_folder() {
  local dir=$1 ref=$2 what=$3 f name
  for f in "$dir"/*; do
    [ -e "$f" ] || continue
    name=$(basename "$f")
    case "$name" in
      *.tmp | samples.log) continue ;;  # the log: records in the order they finished
      summary.json)
        cmp -s <(without_wall_time "$f") <(without_wall_time "$ref/$name") ||
          fail "$what: summary.json is not the uninterrupted run's" ;;
      *)
        [ -e "$ref/$name" ] || fail "$what: left $name, which an uninterrupted run does not write"
        cmp -s "$f" "$ref/$name" || fail "$what: $name is not the uninterrupted run's (truncated?)" ;;
    esac
  done
}

# --- a run -------------------------------------------------------------------------
scenario=problems/examples/simple_hinge.yaml
run=("$sepsim" run "$scenario" --set "output.interval=0.001 s")
start=$(now)
"${run[@]}" -o "$work/run_ref" >/dev/null || fail "the uninterrupted run failed"
t_run=$(awk -v a="$start" -v b="$(now)" 'BEGIN { print b - a }')
for f in history.csv summary.json resolved.json; do
  [ -s "$work/run_ref/$f" ] || fail "the uninterrupted run wrote no $f"
done
cp -r "$work/run_ref" "$work/run"  # the previous complete outputs
kills=0 finished=0 in_write=0
for i in $(seq 1 5); do
  rm -f "$work/run/"*.tmp  # so that one left now is this run's
  kill_after "$(draw_delay "$t_run")" "${run[@]}" -o "$work/run"
  if compgen -G "$work/run/*.tmp" >/dev/null; then in_write=$((in_write + 1)); fi
  check_folder "$work/run" "$work/run_ref" "run killed ($i)"
  kills=$((kills + 1))
  # summary.json says the run finished: a run removes the earlier one first and writes its
  # own last, so it may be absent; the other files are never removed.
  for f in history.csv resolved.json; do
    [ -e "$work/run/$f" ] || fail "run killed ($i): the previous $f is gone"
  done
  if [ -e "$work/run/summary.json" ]; then finished=$((finished + 1)); fi
done
echo "run: $kills kills within $(printf %.3f "$t_run") s runs ($in_write while writing a file, $finished after the end); every output left whole"

# --- a Monte Carlo study -----------------------------------------------------------
study=problems/examples/montecarlo_nesc.yaml
mc=("$sepsim" montecarlo "$study" --samples 200 --threads 2)
start=$(now)
"${mc[@]}" --out "$work/mc_ref" >/dev/null || fail "the uninterrupted study failed"
t_mc=$(awk -v a="$start" -v b="$(now)" 'BEGIN { print b - a }')
for f in samples.csv statistics.json; do
  [ -s "$work/mc_ref/$f" ] || fail "the uninterrupted study wrote no $f"
done
for i in $(seq 1 3); do
  dir="$work/mc$i"
  kill_after "$(draw_delay "$t_mc")" "${mc[@]}" --out "$dir"
  # samples.log is the study's log (appended record by record, read back by --resume);
  # the tables must be whole or absent.
  mkdir -p "$dir"
  for f in "$dir"/*; do
    [ -e "$f" ] || continue
    case "$(basename "$f")" in
      samples.log | *.tmp) ;;
      *) cmp -s "$f" "$work/mc_ref/$(basename "$f")" ||
           fail "study killed ($i): $(basename "$f") is not the uninterrupted study's" ;;
    esac
  done
  if [ -e "$dir/samples.log" ]; then
    "${mc[@]}" --resume --out "$dir" >/dev/null || fail "study killed ($i): --resume failed"
  else
    "${mc[@]}" --out "$dir" >/dev/null || fail "study killed ($i) before its log: the rerun failed"
  fi
  check_folder "$dir" "$work/mc_ref" "study killed ($i), then resumed"
done
# A complete study resumed (all samples found done: the tables are written again), killed
# over its previous complete tables.
start=$(now)
"${mc[@]}" --resume --out "$work/mc1" >/dev/null || fail "resuming a complete study failed"
t_resume=$(awk -v a="$start" -v b="$(now)" 'BEGIN { print b - a }')
for i in $(seq 1 3); do
  kill_after "$(draw_delay "$t_resume")" "${mc[@]}" --resume --out "$work/mc1"
  check_folder "$work/mc1" "$work/mc_ref" "complete study rewritten and killed ($i)"
  for f in samples.csv statistics.json; do
    [ -e "$work/mc1/$f" ] || fail "complete study rewritten and killed ($i): the previous $f is gone"
  done
done
echo "montecarlo: 6 kills within $(printf %.3f "$t_mc") s studies; every table left whole or absent, the resumed ones identical"
