"""The environment a non-Python FMI host needs to run a pythonfmu FMU, as shell `export` lines.

Our own FMUs no longer need it: their shim (fmus/native/fmi2_shim.c) loads libpython and sets
PYTHONHOME/PYTHONPATH from what the build recorded (cosim/native.py, which also takes `libpython` from
here). It stays for third-party pythonfmu FMUs and ours built before the shim, and is harmless for ours.

pythonfmu's export library does not link libpython: it runs the FMU in the interpreter of the process
that loads it. A Python host (fmpy, libcosimpy, OMSimulator's Python API) has one; any other host
(OMSimulator's command line, a C program) needs
- LD_PRELOAD: this interpreter's shared libpython (sysconfig LIBDIR with INSTSONAME or LDLIBRARY),
  without which loading the FMU fails with `undefined symbol: _Py_NoneStruct`;
- PYTHONHOME: the base interpreter's prefix (`sys.base_prefix`), where the standard library is; a
  virtual environment holds none, and pointing at it fails with `No module named 'encodings'`;
- PYTHONPATH: this environment's site-packages, with the one package the FMUs need from their host
  (numpy; numba too where it is installed, for the compiled kernels; pythonfmu is bundled in each FMU).
"""
import shlex
import sys
import sysconfig
from pathlib import Path

from .errors import CosimError


def libpython():
    """The shared libpython of this interpreter, as the dynamic linker loads it."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        raise CosimError(f"this Python ({sys.executable}) has no shared libpython: it was built without "
                         "--enable-shared, so no other program can load it",
                         hint="make the environment from a Python built with --enable-shared (e.g. pyenv "
                              "with PYTHON_CONFIGURE_OPTS=--enable-shared)")
    libdir = Path(sysconfig.get_config_var("LIBDIR"))
    folders = [libdir, libdir / (sysconfig.get_config_var("MULTIARCH") or ""),
               Path(sysconfig.get_config_var("LIBPL"))]
    names = [name for name in (sysconfig.get_config_var(key) for key in ("INSTSONAME", "LDLIBRARY")) if name]
    for folder in folders:
        for name in names:
            if (folder / name).is_file():
                return folder / name
    raise CosimError(f"the shared libpython ({' or '.join(names)}) is in none of "
                     f"{', '.join(str(f) for f in dict.fromkeys(folders))}",
                     hint="find it with `ldconfig -p | grep libpython` and give that path as LD_PRELOAD")


def host_environment():
    """{variable: value} of LD_PRELOAD, PYTHONHOME and PYTHONPATH for a non-Python host on Linux."""
    if not sys.platform.startswith("linux"):
        raise CosimError(f"host-env knows Linux hosts only (this is {sys.platform})",
                         hint="on another system, put the Python shared library where the host finds it and "
                              f"set PYTHONHOME={sys.base_prefix} and PYTHONPATH to this environment's "
                              "site-packages")
    site = dict.fromkeys(sysconfig.get_path(key) for key in ("purelib", "platlib"))
    return {"LD_PRELOAD": str(libpython()), "PYTHONHOME": sys.base_prefix, "PYTHONPATH": ":".join(site)}


def export_lines():
    """`export NAME=value` for each variable of `host_environment`, quoted for a POSIX shell."""
    return [f"export {name}={shlex.quote(value)}" for name, value in host_environment().items()]
