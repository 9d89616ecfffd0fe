"""`python -m cosim.ssp REQUEST RESULT`: the child process of an isolated libcosim run."""
import sys

from .libcosim import child

child(sys.argv[1], sys.argv[2])
