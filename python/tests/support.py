"""Shared set-up of the Python tests: where the sources, the command and the data are."""
import json
import os
import subprocess
import tempfile

SOURCE = os.environ.get("SEPSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("SEPSIM_CLI", os.path.join(SOURCE, "build", "release", "cli", "sepsim"))
HINGE = os.path.join(SOURCE, "problems", "examples", "simple_hinge.yaml")
ABORT = os.path.join(SOURCE, "problems", "abort_mach1p63.yaml")


def cli(*args):
    """Runs the sepsim command; returns (exit status, stdout, stderr)."""
    p = subprocess.run([CLI, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def temp_dir(test):
    d = tempfile.TemporaryDirectory(prefix="sepsim_pytest_")
    test.addCleanup(d.cleanup)
    return d.name


def without_wall_time(summary):
    """A summary without the one value that is not reproducible (the integrator's wall time)."""
    s = json.loads(json.dumps(summary))
    s.get("integrator", {}).pop("wall_time_s", None)
    return s
