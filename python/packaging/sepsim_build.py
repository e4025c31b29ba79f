"""The PEP 517 build backend of `pip install .` (pyproject.toml): builds the pybind11
module sepsim._core with the project's CMake and packs it with python/sepsim/__init__.py
into a wheel. It uses only the standard library, so pip's isolated build environment needs
no package from an index (`requires = []`).

Where the module comes from:
* SEPSIM_PREBUILT=DIR (environment) or `--config-settings prebuilt=DIR`: an existing
  build folder whose python/sepsim/_core*.so is taken as it is (e.g. build/release after
  `cmake --build --preset release`); the build is not repeated;
* otherwise CMake configures build/pip (release options, SEPSIM_PYTHON on, tests off) and
  builds the module there (the first time as long as a release build: minutes; ccache is
  used when installed).
The module is built for the interpreter running pip, and refused if its ABI suffix is not
that interpreter's.
"""
import base64
import glob
import hashlib
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile

NAME = "sepsim"
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def _version():
    with open(os.path.join(ROOT, "CMakeLists.txt")) as f:
        m = re.search(r"project\(sepsim VERSION ([0-9.]+)", f.read())
    if not m:
        raise RuntimeError("sepsim_build: no project version in CMakeLists.txt")
    return m.group(1)


def _tag():
    impl = "cp%d%d" % sys.version_info[:2]
    plat = sysconfig.get_platform().replace("-", "_").replace(".", "_")
    return impl, impl, plat


def _metadata(version):
    return ("Metadata-Version: 2.1\n"
            f"Name: {NAME}\n"
            f"Version: {version}\n"
            "Summary: Separation dynamics of clustered launch vehicles (Python front end)\n"
            "Requires-Python: >=3.9\n"
            "Requires-Dist: numpy\n"
            "Requires-Dist: pandas\n")


def _module(config_settings):
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    prebuilt = (config_settings or {}).get("prebuilt") or os.environ.get("SEPSIM_PREBUILT")
    if prebuilt:
        build = os.path.abspath(prebuilt)
    else:
        build = os.path.join(ROOT, "build", "pip")
        configure = ["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                     "-DSEPSIM_PYTHON=ON", "-DSEPSIM_BUILD_TESTS=OFF",
                     f"-DSEPSIM_PYTHON_EXECUTABLE={sys.executable}"]
        if shutil.which("ccache"):
            configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        subprocess.run(configure, check=True, stdout=sys.stderr)
        jobs = os.environ.get("SEPSIM_JOBS", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", build, "--target", "sepsim_python", "-j", jobs],
                       check=True, stdout=sys.stderr)
    found = glob.glob(os.path.join(build, "python", NAME, "_core*.so"))
    if not found:
        raise RuntimeError(f"sepsim_build: no python/{NAME}/_core*.so in {build} "
                           "(configure with SEPSIM_PYTHON=ON and build the target sepsim_python)")
    module = found[0]
    if not module.endswith(suffix):
        raise RuntimeError(f"sepsim_build: {module} is not built for this interpreter "
                           f"({sys.executable}, modules end in {suffix})")
    return module


def _record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def _write_wheel(wheel_directory, files, version):
    """files: (name in the wheel, bytes). Returns the wheel's file name."""
    tag = "-".join(_tag())
    dist_info = f"{NAME}-{version}.dist-info"
    files = list(files)
    files.append((f"{dist_info}/METADATA", _metadata(version).encode()))
    files.append((f"{dist_info}/WHEEL", ("Wheel-Version: 1.0\nGenerator: sepsim_build\n"
                                         f"Root-Is-Purelib: false\nTag: {tag}\n").encode()))
    record = [_record_line(n, d) for n, d in files] + [f"{dist_info}/RECORD,,"]
    files.append((f"{dist_info}/RECORD", ("\n".join(record) + "\n").encode()))
    wheel = f"{NAME}-{version}-{tag}.whl"
    path = os.path.join(wheel_directory, wheel)
    tmp = path + ".part"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files:
            info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (0o755 if name.endswith(".so") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    os.replace(tmp, path)
    return wheel


# --- PEP 517 hooks -----------------------------------------------------------------------

def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    version = _version()
    dist_info = os.path.join(metadata_directory, f"{NAME}-{version}.dist-info")
    os.makedirs(dist_info, exist_ok=True)
    with open(os.path.join(dist_info, "METADATA"), "w") as f:
        f.write(_metadata(version))
    return os.path.basename(dist_info)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    version = _version()
    module = _module(config_settings)
    with open(os.path.join(ROOT, "python", NAME, "__init__.py"), "rb") as f:
        init = f.read()
    with open(module, "rb") as f:
        core = f.read()
    return _write_wheel(wheel_directory, [(f"{NAME}/__init__.py", init),
                                          (f"{NAME}/{os.path.basename(module)}", core)], version)


def build_sdist(sdist_directory, config_settings=None):
    raise RuntimeError("sepsim_build: no source distribution; install from the repository "
                       "(pip install .) or build the wheel")
