"""Where the project's files go, whatever the current folder: never relative to it.

- PROJECT: the source tree this package runs from (the folder with pyproject.toml), or None for an
  installed copy.
- FMU_DIR: the built FMUs: UVMS_FMU_DIR if set (the tests set it: they never write into the checkout),
  else PROJECT/build/fmus, else in the user's cache (UVMS_CACHE_DIR, else $XDG_CACHE_HOME/uvms-cosim,
  else ~/.cache/uvms-cosim); the native shim and extracted SSPs go beside it.
- workspace(path): the folder whose results/ holds the results of the scenario or sweep file at `path`:
  PROJECT for a file inside the project, else the file's own folder.
"""
import os
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent
PROJECT = _ROOT if (_ROOT / "pyproject.toml").is_file() and (_ROOT / "fmus").is_dir() else None


def _cache():
    if os.environ.get("UVMS_CACHE_DIR"):
        return Path(os.environ["UVMS_CACHE_DIR"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "uvms-cosim"


FMU_DIR = (Path(os.environ["UVMS_FMU_DIR"]) if os.environ.get("UVMS_FMU_DIR") else
           PROJECT / "build" / "fmus" if PROJECT else _cache() / "fmus")


def workspace(path):
    """PROJECT if `path` lies inside it, else the folder of `path`."""
    path = Path(path).resolve()
    if PROJECT is not None and path.is_relative_to(PROJECT):
        return PROJECT
    return path.parent


def results_dir(path):
    """The results/ folder of the scenario or sweep file at `path`."""
    return workspace(path) / "results"
