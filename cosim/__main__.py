"""`python -m cosim`: the command line (cli.py), or, in a Python without the project's dependencies (the
checkout run with the system's python instead of the venv's), one message saying which Python to use."""
import sys

try:
    from .cli import main
except ModuleNotFoundError as exc:
    if exc.name is None or exc.name.split(".")[0] in ("cosim", "fmus", "mission"):
        raise
    sys.stderr.write(
        f"error: this Python ({sys.executable}) lacks {exc.name!r}, which the project needs\n"
        "  hint: run the project's virtual environment: `.venv/bin/python -m cosim ...`, or "
        "`source .venv/bin/activate` once in this shell (set up by `python3 -m venv .venv && "
        ".venv/bin/pip install -e \".[test]\"`, README)\n")
    sys.exit(2)

main(prog_name="python -m cosim")
