"""The libcosim cross-check (a test and comparison tool, not part of `cosim.ssp`'s surface): an SSP
archive run in libcosim (libcosimpy), by default in a child process, to compare with this master, and
libcosim's step size convention for our master (docs/ssp.md, "The measured match with libcosim")."""
import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import CosimError
from ..system import TICKS_PER_SECOND, to_ticks
from .xml import OMS_TYPE, OSP_TYPE, SSD_NAME, annotations, first_element, parse, qname


@dataclass
class LibcosimRun:
    time: list                                   # s, after each step (the first row is t = start + step)
    columns: dict = field(default_factory=dict)  # "unit.variable" -> list of values at `time`
    process: object = None                       # LibcosimProcess of an isolated run


@dataclass
class LibcosimProcess:
    returncode: int
    stderr: str


def run_libcosim(ssp, variables, scenario_json=None, stop=None, step=None, isolated=True):
    """Run an SSP archive in libcosim (libcosimpy) and read `variables` ("unit.var") after every step.

    The step is the archive's (the libcosim annotation, else the OMSimulator one) unless given; the
    OSP scenario file, if given, is loaded before the first step (its times are relative to the start).
    isolated: run libcosim in a child process (the default), so that the FMUs' Python modules are not
    shared with fmpy instances of this process and nothing native of libcosim's can end this one;
    the child's exit status is kept in `run.process`.
    """
    if isolated:
        return _run_isolated(ssp, variables, scenario_json, stop, step)
    try:
        from libcosimpy import CosimLogging
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimManipulator import CosimManipulator
        from libcosimpy.CosimObserver import CosimObserver
    except ImportError:
        raise CosimError("libcosimpy is not installed", hint="pip install libcosimpy") from None
    CosimLogging.log_output_level(CosimLogging.CosimLogLevel.WARNING)   # its default prints every FMI call
    ssp = Path(ssp)
    start, stop, step = _times(ssp, stop, step)
    step_ns = to_ticks(step)
    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=step_ns)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    manager = None
    if scenario_json is not None:
        manager = CosimManipulator.create_scenario_manager()
        execution.add_manipulator(manager)
        if not execution.load_scenario(manager, str(scenario_json)):
            raise CosimError("libcosim refused the scenario file", where=str(scenario_json))
    run = _run(execution, observer, variables, ssp, to_ticks(start), to_ticks(stop), step_ns)
    # free the execution (and with it the FMU instances) now, before the observer and the manager
    del execution, observer, manager
    return run


def _times(ssp, stop, step):
    """(start, stop, step) of the archive's default experiment and step annotations, unless given."""
    with zipfile.ZipFile(ssp) as archive:
        root, _ = parse(archive.read(SSD_NAME), f"{ssp}:{SSD_NAME}")
    experiment = root.find(qname("ssd", "DefaultExperiment"))
    start = float(experiment.get("startTime", "0"))
    stop = float(experiment.get("stopTime")) if stop is None else stop
    if step is None:
        el = first_element(annotations(experiment, OSP_TYPE), "FixedStepAlgorithm")
        el = el if el is not None else first_element(annotations(root.find(qname("ssd", "System")), OMS_TYPE),
                                                     "FixedStepMaster")
        step = float(el.get("baseStepSize") or el.get("stepSize"))
    return start, stop, step


def _run(execution, observer, variables, ssp, start, stop, step_ns):
    """Step the execution from tick `start` to `stop`, reading the variables after every step."""
    wanted = _references(execution, variables, ssp)
    run = LibcosimRun([], {ref: [] for ref in variables})
    for n in range(1, round((stop - start) / step_ns) + 1):
        if not execution.step(1):
            raise CosimError(f"libcosim failed in the step to t = {(start + n * step_ns) / 1e9:g} s", where=str(ssp))
        run.time.append((start + n * step_ns) / TICKS_PER_SECOND)
        for index, pairs in wanted.items():
            values = observer.last_real_values(index, [vr for _, vr in pairs])
            for (ref, _), value in zip(pairs, values):
                run.columns[ref].append(value)
    return run


def _references(execution, variables, ssp):
    """{slave index: [("unit.var", value reference)]} of the variables to read."""
    wanted = {}
    for ref in variables:
        unit, _, var = ref.partition(".")
        index = execution.slave_index_from_instance_name(unit)
        if index is None:
            raise CosimError(f"libcosim has no slave {unit!r}", where=str(ssp))
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        if var not in refs:
            raise CosimError(f"libcosim's slave {unit!r} has no variable {var!r}", where=str(ssp))
        wanted.setdefault(index, []).append((ref, refs[var]))
    return wanted


def _run_isolated(ssp, variables, scenario_json, stop, step):
    """run_libcosim in a child process (`python -m cosim.ssp._libcosim_check`, see `child`)."""
    import subprocess
    import sys
    request = {"ssp": str(ssp), "variables": list(variables), "stop": stop, "step": step,
               "scenario_json": None if scenario_json is None else str(scenario_json)}
    with tempfile.TemporaryDirectory(prefix="cosim_libcosim_") as tmp:
        result = Path(tmp) / "run.json"
        env = dict(os.environ)
        root = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        command = [sys.executable, "-m", "cosim.ssp._libcosim_check", json.dumps(request), str(result)]
        proc = subprocess.run(command, capture_output=True, text=True, env=env)
        if not result.is_file():
            message = proc.stderr.strip().splitlines()[-12:]
            raise CosimError("libcosim did not complete the run (exit status "
                             f"{proc.returncode}):\n" + "\n".join(message), where=str(ssp))
        outcome = json.loads(result.read_text())
    if "error" in outcome:
        raise CosimError(outcome["error"]["message"], where=outcome["error"]["where"],
                         hint=outcome["error"]["hint"])
    return LibcosimRun(outcome["time"], outcome["columns"], LibcosimProcess(proc.returncode, proc.stderr))


def child(request, result):
    """`python -m cosim.ssp._libcosim_check REQUEST RESULT`: one isolated libcosim run (see run_libcosim)."""
    spec = json.loads(request)
    try:
        run = run_libcosim(spec["ssp"], spec["variables"], spec["scenario_json"], spec["stop"],
                           spec["step"], isolated=False)
        outcome = {"time": run.time, "columns": run.columns}
    except CosimError as exc:
        outcome = {"error": {"message": exc.message, "where": exc.where, "hint": exc.hint}}
    tmp = Path(result).with_suffix(".part")
    tmp.write_text(json.dumps(outcome))          # floats in their shortest exact form: read back bit-exact
    os.replace(tmp, result)


def libcosim_step_convention(system):
    """Make the units of `system` receive the communication step size libcosim passes to fmi2DoStep.

    libcosim keeps time in integer nanoseconds, as this master does, but hands an FMU the step as
    `to_double_duration(h, t) = (t + h)/1e9 - t/1e9`, which differs from `h` by an ulp at many
    communication points (0.03 - 0.02 = 0.009999999999999998); this master passes `h` itself. With
    this adapter our Jacobi runs give libcosim's results to the last bit (docs/ssp.md).

    libcosim's fixed-step algorithm reads every output once after the step, before it sets any input:
    an output fed through from an input (the arm's wrench on the vehicle's pose) is read at the inputs
    the unit stepped with. The units are marked so that this master does the same (no refresh at the
    step's end, algorithm.py).
    """
    step_ticks = system.step_ticks
    for unit in system.units.values():
        unit.outputs_follow_inputs = False
        do_step = unit.do_step

        def stepped(time, step, do_step=do_step):
            tick = round(time * TICKS_PER_SECOND)
            return do_step(time, (tick + step_ticks) / TICKS_PER_SECOND - tick / TICKS_PER_SECOND)
        unit.do_step = stepped
    return system


if __name__ == "__main__":
    import sys
    child(sys.argv[1], sys.argv[2])
