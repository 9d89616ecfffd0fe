"""Preloaded into every worker process of a local sweep cluster (Dask's `preload`), as it starts.

A terminal's Ctrl-C reaches the whole process group: the workers ignore it, and the sweep's own process,
which hears it, cancels the cases and stops them (cosim/sweep/execute.py), so no worker prints its
interrupted state.
"""
import signal


def dask_setup(worker):
    signal.signal(signal.SIGINT, signal.SIG_IGN)
