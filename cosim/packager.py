"""Pack one staged unit into an FMU with pythonfmu; run by cosim.build in a fresh interpreter.

Usage: python packager.py SCRIPT BUNDLE_DIR DEST.fmu [FILE ...]   (FILEs: more files for resources/, e.g. a
Replay FMU's data and spec: cosim/replay.py)
"""
import sys

from pythonfmu.builder import FmuBuilder


def main(script, bundle_dir, dest, *files):
    FmuBuilder.build_FMU(script, dest=dest, project_files=[bundle_dir, *files])


if __name__ == "__main__":
    main(*sys.argv[1:])
