"""Pack one staged unit into an FMU with pythonfmu; run by cosim.build in a fresh interpreter.

Usage: python packager.py SCRIPT BUNDLE_DIR DEST.fmu
"""
import sys

from pythonfmu.builder import FmuBuilder


def main(script, bundle_dir, dest):
    FmuBuilder.build_FMU(script, dest=dest, project_files=[bundle_dir])


if __name__ == "__main__":
    main(*sys.argv[1:4])
