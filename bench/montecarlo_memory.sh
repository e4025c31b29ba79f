#!/usr/bin/env bash
# Peak memory of a whole Monte Carlo study by sample count: /usr/bin/time -v's maximum
# resident set size of `sepsim montecarlo` (run, merge, table and statistics), its wall
# time, and the statistics regime (exact, or streaming with the largest percentile rank
# bound and Spearman error). With a second binary (BASE=path) the same studies run with it
# too and the tables are compared byte for byte (statistics.json too below the exact
# threshold).
#
# Usage: bench/montecarlo_memory.sh [STUDY.yaml] [SAMPLES...]
#   default: problems/examples/montecarlo_nesc.yaml 2000 20000 200000
#   THREADS=k (default 1), SEPSIM=path (default build/release/cli/sepsim), BASE=path
set -euo pipefail
cd "$(dirname "$0")/.."
study="${1:-problems/examples/montecarlo_nesc.yaml}"
shift || true
counts=("$@")
[ ${#counts[@]} -eq 0 ] && counts=(2000 20000 200000)
sepsim="${SEPSIM:-build/release/cli/sepsim}"
threads="${THREADS:-1}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

measure() {  # binary, samples, folder: prints "peak_MB wall_s"
  /usr/bin/time -v "$1" montecarlo "$study" --samples "$2" --threads "$threads" --out "$3" \
      > "$3.out" 2> "$3.time"
  awk -F': ' '/Maximum resident/ { rss = $2 / 1024 } /Elapsed/ { n = split($2, t, ":");
       w = (n == 3 ? t[1] * 3600 + t[2] * 60 + t[3] : t[1] * 60 + t[2]) }
       END { printf "%.1f MB  %.1f s", rss, w }' "$3.time"
}

regime() {  # statistics.json: exact, or the largest stated errors
  /usr/bin/python3 - "$1/statistics.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
if "estimators" not in s:
    print("exact")
else:
    cols = list(s["inputs"].values()) + list(s["figures"].values())
    e = max(c["percentile_rank_error"] for c in cols)
    n = s["ok"]
    actual = 0
    for c in cols:
        for name, (lo, hi) in c["percentile_ranks"].items():
            p = {"p01": .01, "p05": .05, "p10": .1, "p50": .5, "p90": .9, "p95": .95, "p99": .99}[name]
            t = int((c["count"] - 1) * p) + 1
            actual = max(actual, lo - t if t < lo else t - hi if t > hi else 0)
    sp = max(v for f in s["figures"].values() for v in f["spearman_error"].values() if v is not None)
    print(f"streaming: rank bound {e} ({e / n:.2e} n), actual rank error <= {actual}, spearman error <= {sp:.3g}")
EOF
}

echo "study $study, threads $threads, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
for n in "${counts[@]}"; do
  line="$n samples: $(measure "$sepsim" "$n" "$out/new$n")"
  if [ -n "${BASE:-}" ]; then
    line="$line   base: $(measure "$BASE" "$n" "$out/base$n")"
    cmp -s "$out/new$n/samples.csv" "$out/base$n/samples.csv" && line="$line   tables identical" \
        || line="$line   TABLES DIFFER"
    if cmp -s "$out/new$n/statistics.json" "$out/base$n/statistics.json"; then
      line="$line, statistics identical"
    fi
    rm -rf "$out/base$n"
  fi
  echo "$line   [$(regime "$out/new$n")]"
  rm -rf "$out/new$n"
done
