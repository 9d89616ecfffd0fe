"""Replaying trials: each trial's scenario run in-process through the master, scored, drawn; many trials
on a pool of worker processes (one per core) with a progress bar.

A worker keeps the trials it has read (and the compiled kernels) from task to task, so an identification,
which replays the same trials many times with new parameters, reads each log once per worker.
"""
import multiprocessing
import os
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from cosim.errors import CosimError

from .trials import load_trial

_TRIALS = {}      # (data_dir, trial id) -> Trial, in this process


def trial(data_dir, trial_id):
    """The trial, read once per process."""
    key = (str(data_dir), trial_id)
    if key not in _TRIALS:
        _TRIALS[key] = load_trial(data_dir, trial_id)
    return _TRIALS[key]


def simulate(trial_, folder, params=None, step=None, csv=True, trim=False):
    """(columns, rows) of the trial's replay (trial_scenario.py) run in-process; its CSV and sidecar
    `folder/<ID>.csv` when `csv`; with `trim`, (columns, rows, (phi, theta)): the model's static
    equilibrium in the trial's start pose (cosim/trim.py) too, None where it has none. A run that fails is a CosimError naming
    the trial."""
    from cosim.runner import run_system
    from cosim.scenario import load
    from cosim.system import build_system

    from .trial_scenario import STEP_S, trial_scenario

    folder = Path(folder)
    path = trial_scenario(trial_, folder / "scenarios", params, step or STEP_S)
    system = build_system(load(path), mode="in-process")
    equilibrium = None
    if trim:
        from cosim.trim import solve

        try:
            equilibrium = solve(system.scenario, system.units, system.start_values, system.connections)
        except CosimError:          # no stable trim in this pose: the trial is still replayed, unscored for trim
            equilibrium = None
    result = run_system(system, folder / f"{trial_.id}.csv" if csv else None, timing=False)
    if not result.complete:
        raise CosimError(f"the replay of trial {trial_.id} failed at t = {result.simulated:.2f} s: {result.error}",
                         where=str(path))
    if trim:
        return result.columns, result.rows, equilibrium and (equilibrium.phi, equilibrium.theta)
    return result.columns, result.rows


def _task(data_dir, trial_id, folder, params, step, figure):
    from .evaluate import evaluate

    try:
        t = trial(data_dir, trial_id)
        columns, rows, trim = simulate(t, folder, params, step, csv=True, trim=True)
        record = evaluate(t, columns, rows, trim=trim)
        if figure:
            from .figures import trial_figure
            trial_figure(t, columns, rows, record, Path(folder) / f"{trial_id}.png")
        return record
    except CosimError as exc:
        return {"id": trial_id, "status": "failed", "error": str(exc)}
    except Exception as exc:     # anything unforeseen fails this trial only, with what it was
        return {"id": trial_id, "status": "failed", "error": f"internal error: {type(exc).__name__}: {exc}"}


def _work(folder):
    """A folder of this process' own inside `folder` (concurrent replays of one trial never share files)."""
    return Path(folder) / f"w{os.getpid()}"


def _residual_task(data_dir, trial_id, folder, params, step):
    from .evaluate import residuals

    t = trial(data_dir, trial_id)
    columns, rows = simulate(t, _work(folder), params, step, csv=False)
    return residuals(t, columns, rows)


def _record_task(data_dir, trial_id, folder, params, step):
    from .evaluate import evaluate

    t = trial(data_dir, trial_id)
    columns, rows, trim = simulate(t, _work(folder), params, step, csv=False, trim=True)
    return evaluate(t, columns, rows, trim=trim)


def _ignore_sigint():
    """A worker leaves Ctrl-C to the parent, which keeps what is done and cancels the rest."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


class Pool:
    """Worker processes replaying trials; `map` returns the records in the order of the IDs."""

    def __init__(self, workers=None):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._executor = ProcessPoolExecutor(self.workers, mp_context=_context(), initializer=_ignore_sigint)

    def map(self, data_dir, ids, folder, params=None, step=None, figure=False, progress=None):
        futures = {self._executor.submit(_task, str(data_dir), i, str(folder), params, step, figure): i
                   for i in ids}
        records = {}
        try:
            for future in as_completed(futures):
                records[futures[future]] = future.result()
                if progress is not None:
                    progress.update(1)
        except KeyboardInterrupt:       # Ctrl-C: what is done is kept, the rest is marked
            for future in futures:
                future.cancel()
            return [records.get(i, {"id": i, "status": "interrupted", "error": "interrupted (Ctrl-C)"}) for i in ids]
        except BrokenProcessPool as exc:    # a worker died (killed, out of memory): the rest cannot run
            return [records.get(i, {"id": i, "status": "failed", "error": f"a worker process died: {exc}"})
                    for i in ids]
        return [records[i] for i in ids]

    def _jobs(self, task, data_dir, jobs, folder, step):
        futures = [self._executor.submit(task, str(data_dir), i, str(folder), params, step) for i, params in jobs]
        return [f.result() for f in futures]

    def residuals(self, data_dir, jobs, folder, step=None):
        """The residual vector (evaluate.residuals) of each (trial ID, params) job, in order."""
        return self._jobs(_residual_task, data_dir, jobs, folder, step)

    def records(self, data_dir, jobs, folder, step=None):
        """The record (evaluate.evaluate) of each (trial ID, params) job, in order; no files kept."""
        return self._jobs(_record_task, data_dir, jobs, folder, step)

    def close(self):
        self._executor.shutdown(cancel_futures=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
