import os
import sys

from .cli import main

try:
    main(prog_name="python -m cosim")
except SystemExit as exc:
    from .units.fmu import FAILED_PYTHONFMU
    if not FAILED_PYTHONFMU:
        raise
    # A pythonfmu FMU failed a call in this run: the results and the message are out, so end the process
    # without the interpreter's teardown, in which pythonfmu 0.7's native library has been seen to abort
    # with glibc's "corrupted double-linked list" after such a failure (a workaround, not a fix: issue 17,
    # docs/fmu-build.md).
    code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
