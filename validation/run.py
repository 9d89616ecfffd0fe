"""Replaying trials: each trial's scenario run in-process through the master, scored, drawn; many trials
on a pool of worker processes (one per core) with a progress bar.

A worker keeps the trials it has read (and the compiled kernels) from task to task, so an identification,
which replays the same trials many times with new parameters, reads each log once per worker.
"""
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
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
    equilibrium in the trial's start pose (cosim/trim.py) too. A run that fails is a CosimError naming
    the trial."""
    from cosim.runner import run_system
    from cosim.scenario import load
    from cosim.system import build_system

    from .trial_scenario import STEP_S, trial_scenario

    folder = Path(folder)
    path = trial_scenario(trial_, folder / "scenarios", params, step or STEP_S)
    system = build_system(load(path), mode="in-process")
    if trim:
        from cosim.trim import solve

        equilibrium = solve(system.scenario, system.units, system.start_values, system.connections)
    result = run_system(system, folder / f"{trial_.id}.csv" if csv else None, timing=False)
    if not result.complete:
        raise CosimError(f"the replay of trial {trial_.id} failed at t = {result.simulated:.2f} s: {result.error}",
                         where=str(path))
    if trim:
        return result.columns, result.rows, (equilibrium.phi, equilibrium.theta)
    return result.columns, result.rows


def _task(data_dir, trial_id, folder, params, step, figure):
    from .evaluate import evaluate

    try:
        t = trial(data_dir, trial_id)
        columns, rows, trim = simulate(t, folder, params, step, csv=True, trim=True)
        record = evaluate(t, columns, rows, params, trim=trim)
        if figure:
            from .figures import trial_figure
            trial_figure(t, columns, rows, record, Path(folder) / f"{trial_id}.png")
        return record
    except CosimError as exc:
        return {"id": trial_id, "status": "failed", "error": str(exc)}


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
    return evaluate(t, columns, rows, params, trim=trim)


def _context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


class Pool:
    """Worker processes replaying trials; `map` returns the records in the order of the IDs."""

    def __init__(self, workers=None):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._executor = ProcessPoolExecutor(self.workers, mp_context=_context())

    def map(self, data_dir, ids, folder, params=None, step=None, figure=False, progress=None):
        futures = {self._executor.submit(_task, str(data_dir), i, str(folder), params, step, figure): i
                   for i in ids}
        records = {}
        for future in as_completed(futures):
            records[futures[future]] = future.result()
            if progress is not None:
                progress.update(1)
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
