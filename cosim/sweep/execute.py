"""Running the cases on Dask distributed: a LocalCluster of one single-threaded worker process per core
(pythonfmu units share one interpreter per process, so one case at a time in each), or the workers of
an existing scheduler. The FMUs are built once here and shipped to the workers with the tasks, never
read from a shared disk; each worker writes them once into a folder of its own.

`run_case` is the task: it runs one case's scenario with the mission's metrics and returns its record
(status, error, wall time, metrics and, on request, the time series' files).
"""
import hashlib
import logging
import multiprocessing
import os
import shutil
import tempfile
import time
from pathlib import Path

from ..errors import CosimError

_SHIPPED = {}     # digest of the shipped FMUs -> the folder this worker process wrote them to


def _materialise(fmus):
    """The folder holding the shipped FMUs {filename: bytes} in this process, written on first use."""
    digest = hashlib.sha256(b"".join(name.encode() + hashlib.sha256(data).digest()
                                     for name, data in sorted(fmus.items()))).hexdigest()
    if digest not in _SHIPPED:
        folder = Path(tempfile.mkdtemp(prefix=f"uvms-sweep-fmus-{digest[:10]}-"))
        for name, data in fmus.items():
            (folder / name).write_bytes(data)
        _SHIPPED[digest] = folder
    return _SHIPPED[digest]


def run_case(case, fmus, series):
    """Run one case: `case` is {key, name, text (the resolved scenario), fmus: {unit: file name}}.

    The built-in units it runs as FMUs are the shipped files; the others run in process, with the imports
    and compiled kernels this worker process keeps from case to case. The time series are recorded into
    memory and written only when `series` asks for them (or a `cold` task, as every task did before
    issue 20). Returns the record: status "ok",
    "failed" (with the error) or "interrupted" (Ctrl-C reached the worker: not a result), wall_s (the
    task), setup_s (reading the scenario and making its units), loop_s (initialisation and time loop).
    """
    from .. import analysis
    from ..runner import run_system
    from ..scenario import load
    from ..system import build_system

    started = time.perf_counter()
    work = Path(tempfile.mkdtemp(prefix="uvms-case-"))
    record = {"key": case["key"], "status": "failed", "error": None, "simulated_s": 0.0, "metrics": {},
              "series": {}}
    try:
        path = work / f"{case['name']}.yaml"
        path.write_text(case["text"])
        scenario = load(path)
        if case["fmus"]:
            folder = _materialise(fmus)
            for unit, filename in case["fmus"].items():
                spec = scenario.spec.units[unit]
                spec.builtin, spec.fmu = None, str(folder / filename)
        system = build_system(scenario)
        record["setup_s"] = round(time.perf_counter() - started, 3)     # the scenario read, the units made
        cold = case.get("cold", False)        # as before issue 20: the CSV written and the units timed anyway
        result = run_system(system, work / f"{case['name']}.csv" if series or cold else None,
                            analyses=analysis.observers(system), timing=cold)
        record["loop_s"] = round(result.wall, 3)                         # initialisation and time loop
        record["simulated_s"] = result.simulated
        record["metrics"] = result.metrics
        if result.complete:
            record["status"] = "ok"
        elif isinstance(result.error, KeyboardInterrupt):
            record["status"] = "interrupted"
        else:
            record["error"] = _message(result.error)
        if series and result.output is not None:
            for produced in (result.output, result.output.with_suffix(".meta.json")):
                if produced.is_file():
                    record["series"][produced.name.replace(case["name"], case["key"])] = produced.read_bytes()
    except KeyboardInterrupt:
        record["status"] = "interrupted"
    except Exception as exc:  # a case that cannot even start is a failed case, not a failed sweep
        record["error"] = _message(exc)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    record["wall_s"] = round(time.perf_counter() - started, 3)
    return record


def _message(error):
    if isinstance(error, CosimError):
        return f"{error.where}: {error.message}" if error.where else error.message
    return f"{type(error).__name__}: {error}"


class Cluster:
    """A Dask client on a fresh LocalCluster (`workers` processes, default one per core) or on the
    scheduler at `address`; a context manager that closes what it started. `dashboard`: the address
    where a local cluster serves Dask's dashboard (None: none; bokeh's start costs about 0.7 s)."""

    def __init__(self, address=None, workers=None, dashboard=None):
        import dask
        from distributed import Client, LocalCluster

        self._local = None
        if address is None:
            # Dask's statistical profiler samples every worker thread every 10 ms, under the GIL the
            # missions need: measured, a 1 kg mission task took 6.73 s with it, 6.43 s without. The
            # workers are forked from a fork server (started once, single-threaded, distributed already
            # imported) rather than spawned where the platform has one (not Windows): their processes
            # end without the interpreter's teardown, so closing the cluster took 0.05 s against 0.45 s.
            methods = multiprocessing.get_all_start_methods()
            with dask.config.set({"distributed.worker.profile.enabled": False,
                                  "distributed.worker.multiprocessing-method":
                                      "forkserver" if "forkserver" in methods else "spawn"}):
                self._local = LocalCluster(n_workers=workers or os.cpu_count(), threads_per_worker=1,
                                           processes=True, dashboard_address=dashboard,
                                           preload=["cosim.sweep.worker_setup"])
            self.client = Client(self._local)
        else:
            try:
                self.client = Client(address, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise CosimError(f"cannot reach the Dask scheduler at {address}: {exc}",
                                 hint="start it with `dask scheduler` and workers with `dask worker ADDRESS "
                                      "--nthreads 1` (docs/sweeps.md), or omit --scheduler to run here") from None
        self._dashboard = dashboard is not None or address is not None

    @property
    def dashboard(self):
        """The dashboard's link, or None when the local cluster serves none."""
        return self.client.dashboard_link if self._dashboard else None

    @property
    def workers(self):
        return len(self.client.scheduler_info(n_workers=-1)["workers"])

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.client.close()
        if self._local is not None:
            # A process that ran pythonfmu FMUs may crash or hang in the interpreter's exit (their
            # embedded modules' teardown); the nanny then kills it after a few seconds, which is the
            # intended end here, so its warning is not shown.
            nanny = logging.getLogger("distributed.nanny")
            level = nanny.level
            nanny.setLevel(logging.ERROR)
            try:
                self._local.close()
            finally:
                nanny.setLevel(level)


def execute(cluster, cases, fmus, series, on_record):
    """Run `cases` (task dicts) on `cluster`, shipping `fmus` {filename: bytes} once to every worker;
    call `on_record(record)` as each finishes, in the order they finish. A worker that dies, or a task
    that raises, gives a failed record; Ctrl-C cancels what is left and is raised again."""
    from distributed import as_completed

    client = cluster.client
    shipped = client.scatter([fmus], broadcast=True)[0] if fmus else None
    futures = {client.submit(run_case, case, shipped if case["fmus"] else {}, series, pure=False,
                             key=f"case-{case['index']}-{case['key'][:12]}"): case for case in cases}
    try:
        for future in as_completed(futures):
            try:
                record = future.result()
            except Exception as exc:  # the worker died (killed, out of memory, a crash in native code)
                record = {"key": futures[future]["key"], "status": "failed", "error": _message(exc),
                          "simulated_s": 0.0, "metrics": {}, "series": {}, "wall_s": None}
            if record["status"] != "interrupted":
                on_record(record)
    except KeyboardInterrupt:
        _quiet(client)                      # Dask's own notes on the tasks cancelled here are not news
        client.cancel(list(futures))
        raise


def _quiet_logging():
    logging.getLogger("distributed").setLevel(logging.ERROR)


def _quiet(client):
    """Only Dask's errors from now on, here and in every worker (its warnings about cancelled tasks and
    restarts; the sweep reports every case's outcome itself)."""
    _quiet_logging()
    try:
        client.run(_quiet_logging)
    except Exception:  # a worker gone already: nothing of it to quiet
        pass
