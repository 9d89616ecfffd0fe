"""Our FMI 2.0 library in front of pythonfmu's, in every FMU we build (`fmus/native/fmi2_shim.c`, whose
header says why: Python in any host, the errors pythonfmu's logger drops, no crash at exit).

`add_shim(fmu, out_dir)` turns a packed pythonfmu FMU into ours: pythonfmu's library moves to
`binaries/linux64/<modelIdentifier>_pythonfmu.so`, the shim becomes `<modelIdentifier>.so`,
`resources/uvms_python.cfg` records the building Python (its libpython, version, prefix and
site-packages: where the shim looks in a host without Python), and the Windows DLL is dropped (the shim
is built for Linux x86_64 only, the one platform we build, so a win64 library would run without it).

The shim is compiled with the machine's C compiler (CC, else cc or gcc) and cached by its source's
SHA-256 under the build folder (`build/native/`); where there is no compiler, the prebuilt copy in
`fmus/native/prebuilt/linux64/` is used, refused when it was built from another source. Refresh it with
`python -m cosim.native` after changing the source (tests/cosim/test_shim.py checks it).
"""
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree

from .catalog import FMUS_ROOT
from .digest import file_sha256
from .errors import CosimError
from .host_env import libpython

SOURCE = FMUS_ROOT / "native" / "fmi2_shim.c"
PREBUILT = FMUS_ROOT / "native" / "prebuilt" / "linux64" / "fmi2_shim.so"
PREBUILT_SOURCE_HASH = PREBUILT.with_name("fmi2_shim.so.source-sha256")
CONFIG = "resources/uvms_python.cfg"
FLAGS = ["-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-Wl,-z,nodelete"]


def source_digest():
    """The SHA-256 of the shim's source: part of every FMU's build hash (cosim/build.py)."""
    return file_sha256(SOURCE)


def compiler():
    """The C compiler to build the shim with, or None."""
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")


def compile_shim(target, cc):
    """Compile the shim into `target` (atomically) with the compiler `cc`."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    staged = target.with_name(f"{target.name}.{os.getpid()}.tmp")
    proc = subprocess.run([cc, *FLAGS, "-o", str(staged), str(SOURCE), "-ldl", "-lpthread"],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        staged.unlink(missing_ok=True)
        raise CosimError(f"compiling the FMUs' native shim with {cc} failed:\n{proc.stderr.strip()}",
                         hint=f"fix {SOURCE}, or unset CC to use cc/gcc")
    os.replace(staged, target)
    return target


def shim_library(out_dir):
    """The shim for the FMUs of `out_dir`: compiled once per source into its build folder, else prebuilt."""
    digest = source_digest()
    cc = compiler()
    if cc:
        cached = Path(out_dir).resolve().parent / "native" / f"fmi2_shim-{digest[:16]}.so"
        return cached if cached.is_file() else compile_shim(cached, cc)
    recorded = PREBUILT_SOURCE_HASH.read_text().strip() if PREBUILT_SOURCE_HASH.is_file() else None
    if not PREBUILT.is_file() or recorded != digest:
        raise CosimError(f"no C compiler to build the FMUs' native shim ({SOURCE.name}), and the prebuilt "
                         f"{PREBUILT} was built from {'another source' if recorded else 'no recorded source'}",
                         hint="install a C compiler (e.g. `apt-get install gcc`), or refresh the prebuilt with "
                              "`python -m cosim.native` on a machine that has one")
    return PREBUILT


def python_config():
    """resources/uvms_python.cfg: the building Python, as key=value lines the shim reads."""
    lines = {"version": f"{sys.version_info.major}.{sys.version_info.minor}", "executable": sys.executable,
             "base_prefix": sys.base_prefix, "site_packages": sysconfig.get_path("purelib")}
    try:
        shared = libpython()
        lines["libpython"] = str(shared)
        lines["soname"] = sysconfig.get_config_var("INSTSONAME") or shared.name
    except CosimError:       # a Python without a shared libpython: the FMUs then run in Python hosts only
        pass
    return "".join(f"{key}={value}\n" for key, value in lines.items())


def _model_identifier(archive):
    root = ElementTree.fromstring(archive.read("modelDescription.xml"))
    return root.find("CoSimulation").get("modelIdentifier")


def add_shim(fmu, out_dir):
    """Put the shim in front of pythonfmu's library in the packed FMU at `fmu` (rewritten in place)."""
    fmu = Path(fmu)
    shim = shim_library(out_dir)
    with zipfile.ZipFile(fmu) as archive:
        identifier = _model_identifier(archive)
        library = f"binaries/linux64/{identifier}.so"
        if library not in archive.namelist():
            raise CosimError(f"{fmu.name} has no {library}: not a pythonfmu FMU for Linux",
                             hint="build it with pythonfmu 0.7 on Linux x86_64")
        with tempfile.NamedTemporaryFile(dir=fmu.parent, suffix=".fmu", delete=False) as staged:
            with zipfile.ZipFile(staged, "w", zipfile.ZIP_DEFLATED) as out:
                for item in archive.infolist():
                    if item.filename.startswith("binaries/win64/"):
                        continue
                    name = f"binaries/linux64/{identifier}_pythonfmu.so" if item.filename == library else item.filename
                    out.writestr(name, archive.read(item))
                out.write(shim, library)
                out.writestr(CONFIG, python_config())
    os.replace(staged.name, fmu)
    return fmu


def refresh_prebuilt():
    """Rebuild the committed prebuilt shim and record the source it came from."""
    cc = compiler()
    if not cc:
        raise CosimError("no C compiler (CC, cc or gcc) to build the prebuilt shim", hint="install gcc")
    compile_shim(PREBUILT, cc)
    PREBUILT_SOURCE_HASH.write_text(source_digest() + "\n")
    return PREBUILT


if __name__ == "__main__":
    print(refresh_prebuilt())
