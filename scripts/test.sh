#!/usr/bin/env bash
# Set up (if needed), build and run the whole test suite. Usage: scripts/test.sh [PRESET]
# (release — the default — or sanitize: AddressSanitizer + UndefinedBehaviorSanitizer).
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
bash scripts/setup.sh "$preset"
ctest --preset "$preset" -j "${SEPSIM_JOBS:-$(nproc)}"
