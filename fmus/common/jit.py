"""Compiled kernels: `@kernel` compiles a numpy function with numba (nopython, cached), or leaves it as
it is when numba is not installed or UVMS_NO_JIT=1 is set, so that the same source is both the
equation-level implementation and the fast one (docs/performance.md).

numba's own cache lives beside the source file, in a folder named after the source's absolute path;
an FMU's sources are unpacked to a new folder at every load, so every run would compile again. The
locator here keys the cache by content instead: a folder under the user's cache directory
(UVMS_CACHE_DIR, else $XDG_CACHE_HOME/uvms-cosim, else ~/.cache/uvms-cosim) named after the kernel's
module (an FMU's bundled package name carries the hash of its sources, docs/fmu-build.md) and a
SHA-256 over every Python file of its folder and of the package's `common` folder (what a kernel can
call). Every load of the same FMU, in any folder and any host, finds its cache; a change to any of
the sources compiles afresh. Staleness inside a folder is numba's own check of the source's hash.

LLVM's optimisation level is 1 unless NUMBA_OPT says otherwise (it only applies when numba is first
imported here): measured on the vehicle's kernels, level 1 compiles in 8.0 s against 12.4 s at numba's
default 3, with the same step time and the same results (no fast-math: IEEE arithmetic at any level).

Each FMU says once, in the log of its first instance, which of the two runs its kernels (`backend`).
"""
import hashlib
import logging
import os
import sys
from pathlib import Path

ENABLED = os.environ.get("UVMS_NO_JIT", "") in ("", "0")

os.environ.setdefault("NUMBA_OPT", "1")

try:
    import numba
    from numba.core import caching
except ImportError:          # numba is optional: without it the kernels run as numpy code
    numba = None


def cache_root():
    """The folder of the compiled kernels."""
    if os.environ.get("UVMS_CACHE_DIR"):
        return Path(os.environ["UVMS_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "uvms-cosim" / f"numba-{numba.__version__}"


def sources_digest(py_file):
    """SHA-256 over the Python files a kernel of `py_file` can depend on: its folder and ../common."""
    folder = Path(py_file).resolve().parent
    digest = hashlib.sha256()
    for directory in dict.fromkeys((folder, folder.parent / "common")):
        for path in sorted(directory.glob("*.py")):
            digest.update(f"{directory.name}/{path.name}\0".encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:20]


if numba is not None:
    class ContentCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
        """numba cache locator for our kernels: the cache folder is named by content, not by path."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            # the module's name too: a cached function refers to its module's globals by that name
            self._cache_path = str(cache_root() / f"{py_func.__module__}-{sources_digest(py_file)}")

        def get_cache_path(self):
            return self._cache_path

        @classmethod
        def from_function(cls, py_func, py_file):
            if not getattr(py_func, "_uvms_kernel", False):
                return None
            return super().from_function(py_func, py_file)

    if ContentCacheLocator not in caching.CacheImpl._locator_classes:
        caching.CacheImpl._locator_classes.insert(0, ContentCacheLocator)


_announced = []          # this copy of the module (ours, or an FMU's bundle) has said it compiles


def _announce(func):
    """Say once per copy of this module that kernels will compile: the first whose cache folder is empty."""
    if _announced or (cache_root() / f"{func.__module__}-{sources_digest(func.__code__.co_filename)}").is_dir():
        return
    _announced.append(func.__module__)
    package = func.__module__.split(".")[0]
    where = "the project's units" if package == "fmus" else f"the FMU {package}"
    logging.getLogger("uvms.compile").info(
        f"compiling the numba kernels of {where} at their first call (once per machine and source version, "
        f"some seconds; cached in {cache_root()})")


def backend():
    """One line saying what runs the kernels here: numba's compiled code (and where its cache is), or the
    numpy code, and why."""
    if numba is None:
        return (f"numba not installed in {sys.executable or sys.prefix}: numpy kernels, same results, slower; "
                "pip install numba for speed")
    if not ENABLED:
        return f"numba {numba.__version__} off (UVMS_NO_JIT=1): numpy kernels, same results, slower"
    return f"numba {numba.__version__}: compiled kernels, cache in {cache_root()}"


def kernel(func):
    """Compile `func` with numba (nopython, cached by content), or return it unchanged."""
    if numba is None or not ENABLED:
        return func
    _announce(func)
    func._uvms_kernel = True
    try:
        return numba.njit(cache=True, nogil=True)(func)
    except RuntimeError:       # no writable cache folder anywhere: compile at every start instead
        return numba.njit(nogil=True)(func)
