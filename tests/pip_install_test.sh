#!/usr/bin/env bash
# `pip install .` from the repository with only Debian's packages: into a fresh venv
# (--system-site-packages, for numpy and pandas), with no package index (--no-index) and
# pip's build isolation on, so the in-tree backend (pyproject.toml) must need nothing from
# an index. The backend takes the module this build already made (SEPSIM_PREBUILT), so the
# test costs the install, not a second build (≈ 10 s). Then, outside the source tree, the
# installed package runs a scenario. Skipped (77) without pip or venv.
# Usage: pip_install_test.sh BUILD_DIR SOURCE_DIR PYTHON
set -euo pipefail
build=$(realpath "$1")
src=$(realpath "$2")
python=${3:-/usr/bin/python3}
"$python" -m pip --version >/dev/null 2>&1 || { echo "SKIP: $python has no pip (python3-pip)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$python" -m venv --system-site-packages "$tmp/venv" >/dev/null 2>&1 ||
  { echo "SKIP: $python -m venv failed (python3-venv)"; exit 77; }
cd "$src"
SEPSIM_PREBUILT=$build PIP_NO_INDEX=1 PIP_DISABLE_PIP_VERSION_CHECK=1 \
  "$tmp/venv/bin/python" -m pip install --no-index --cache-dir "$tmp/cache" . >"$tmp/pip.log" 2>&1 ||
  { cat "$tmp/pip.log"; echo "FAIL: pip install ."; exit 1; }
cd "$tmp"
"$tmp/venv/bin/python" - "$src" "$tmp/venv" <<'PY'
import os, sys
import sepsim
src, venv = sys.argv[1], sys.argv[2]
assert os.path.realpath(sepsim.__file__).startswith(os.path.realpath(venv)), sepsim.__file__
r = sepsim.run(sepsim.load(os.path.join(src, "problems", "examples", "simple_hinge.yaml")))
assert r.status == "reached_end", r.status
assert r.summary["release_times"][0]["joint"] == "aux_hinge"
print("pip install .: sepsim", sepsim._core.__version__, "from", os.path.dirname(sepsim.__file__),
      "ran simple_hinge,", len(r.history), "samples")
PY
"$tmp/venv/bin/python" -m pip uninstall -y sepsim >/dev/null
