"""Shared fixtures: the project's FMUs built once per test run, small third-party test FMUs, and a DCP slave
serving one of our units in a thread (tests/dcp/).

The suite runs in parallel (pytest-xdist, `-n auto` in pyproject.toml; `-n 0` runs it in one process):
every test writes under its tmp_path, serves on a free port (0), and a module whose expensive
module-scoped fixture its tests share is one xdist_group, run by one worker.
"""
import fcntl
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = Path(__file__).resolve().parent / "fixtures"
CHECKOUT_OUTPUTS = ("build", "results")     # what the project's commands write in the checkout; tests never do


def _outputs():
    """{path: mtime} of every file under the checkout's build/ and results/ (a file written and removed
    again by its test leaves nothing)."""
    found = {}
    for folder in CHECKOUT_OUTPUTS:
        for path in (ROOT / folder).rglob("*"):
            try:
                if path.is_file():
                    found[path] = path.stat().st_mtime_ns
            except OSError:             # removed meanwhile
                pass
    return found


SLOW_FIXTURES = {"fmu_dir", "third_party_fmus", "bare_thrusters"}   # each builds FMUs first (fmu_dir: 40 s)


def pytest_collection_modifyitems(config, items):
    """A test that needs FMUs built is `slow`: `-m "not slow"` is the subset a newcomer runs in a minute."""
    for item in items:
        if SLOW_FIXTURES & set(item.fixturenames):
            item.add_marker(pytest.mark.slow)


def pytest_configure(config):
    """The master's FMU folder for the whole run (and its child processes: the xdist workers, the CLI runs):
    outside the checkout, one per checkout and kept between runs, so that what is up to date is not built
    again; the native shim and extracted SSPs go beside it (cosim/paths.py)."""
    if not os.environ.get("UVMS_FMU_DIR"):
        import hashlib
        tag = hashlib.sha256(str(ROOT).encode()).hexdigest()[:12]
        os.environ["UVMS_FMU_DIR"] = str(Path(tempfile.gettempdir()) / f"uvms-cosim-tests-{tag}" / "fmus")


def pytest_sessionstart(session):
    if not os.environ.get("PYTEST_XDIST_WORKER"):
        session.config._checkout_outputs = _outputs()


def pytest_sessionfinish(session, exitstatus):
    """Every test writes under its tmp_path: a file the run added or changed in the checkout's build/ or
    results/ fails the run, named (a command of the project run there meanwhile would show up too)."""
    before = getattr(session.config, "_checkout_outputs", None)
    if before is None:
        return
    written = sorted(str(p.relative_to(ROOT)) for p, t in _outputs().items() if before.get(p) != t)
    if written:
        shown = ", ".join(written[:10]) + (f" and {len(written) - 10} more" if len(written) > 10 else "")
        session.config.get_terminal_writer().line(
            f"ERROR: the tests wrote into the checkout ({len(written)} files): {shown}; every test writes under "
            "its tmp_path (give -o, fmu_dir, extract_to)", red=True)
        session.exitstatus = 1


@pytest.fixture(scope="session")
def fmu_dir():
    """Every catalogue unit built into the tests' FMU folder (UVMS_FMU_DIR, set by pytest_configure: the
    master's default for the whole run, never the checkout's build/fmus), checking the build pipeline on the
    way: the xdist workers of a run share it, the first one to get there builds what is out of date."""
    from cosim.build import build_all
    folder = Path(os.environ["UVMS_FMU_DIR"])
    folder.parent.mkdir(parents=True, exist_ok=True)
    with open(folder.parent / "fmus.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        build_all(folder)
    return folder


@pytest.fixture(scope="session")
def third_party_fmus(tmp_path_factory):
    """FMUs written in the tests with plain pythonfmu, outside the project's code and build."""
    from pythonfmu.builder import FmuBuilder
    out = tmp_path_factory.mktemp("third_party")
    return {p.stem: FmuBuilder.build_FMU(p, dest=out) for p in FIXTURES.glob("tp_*.py")}


KERNEL_REL = 1e-13      # issue 10: a compiled function against the numpy evaluation of its source


def close(a, b, rel=KERNEL_REL):
    """|a - b| <= rel of the magnitude of b, entry by entry (floor: the largest entry of b)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.maximum(np.abs(b), np.abs(b).max())
    return np.all(np.abs(a - b) <= rel * scale)


def numpy_and_compiled(script, *args):
    """The JSON that `script` prints (run with `python -c script ROOT *args` in a child process),
    with UVMS_NO_JIT=1 (the kernels as numpy code) and with the compiled kernels: (numpy, compiled)."""
    def run(env):
        child = subprocess.run([sys.executable, "-c", script, str(ROOT), *args], env={**os.environ, **env},
                               capture_output=True, text=True)
        assert child.returncode == 0, child.stderr
        return json.loads(child.stdout)
    return run({"UVMS_NO_JIT": "1"}), run({})


def write_scenario(folder, text, name="scenario.yaml"):
    path = Path(folder) / name
    path.write_text(text)
    return path


class Served:
    """A DCP slave running in a thread: its object, the DCPX it wrote, the thread and its log lines."""

    def __init__(self, slave, dcpx_path, thread, lines):
        self.slave, self.dcpx, self.thread, self.lines = slave, dcpx_path, thread, lines

    @property
    def port(self):
        return self.slave.port


@pytest.fixture
def serve(tmp_path):
    """serve(unit="thrusters", slave_class=DcpSlave, **options) -> Served, on a free loopback port,
    stopped after the test."""
    from cosim.dcp import dcpx
    from cosim.dcp.commands import unit_factory
    from cosim.dcp.slave import DcpSlave

    started = []

    def start(unit="thrusters", slave_class=DcpSlave, **options):
        make = unit_factory(unit)
        desc = dcpx.describe_unit(make(), "127.0.0.1", 0, 0.01)
        lines = []
        slave = slave_class(make, desc, "127.0.0.1", 0, log=lines.append, **options)
        desc.port = slave.port
        path = dcpx.write(desc, tmp_path / f"{unit}.dcpx")
        thread = threading.Thread(target=slave.serve_forever, daemon=True)
        thread.start()
        started.append(Served(slave, path, thread, lines))
        return started[-1]

    yield start
    for served in started:
        served.slave.stop()
        served.thread.join(2.0)
        served.slave.close()


@pytest.fixture
def serve_process(tmp_path):
    """serve_process(watchdog=0.5) -> the thruster bank served as a DCP slave by `python -m cosim serve` in a
    process of its own, on a free port (its `dcpx`, `port`, `process`), stopped after the test: the SRT
    timing tests, whose slave then never waits for the test's interpreter on a loaded machine."""
    from types import SimpleNamespace

    from cosim.dcp import dcpx

    started = []

    def start(watchdog=0.5):
        path = tmp_path / f"served_{len(started)}.dcpx"
        with open(tmp_path / f"served_{len(started)}.log", "w") as log:
            process = subprocess.Popen([sys.executable, "-m", "cosim", "serve", "thrusters", "--port", "0",
                                        "--watchdog", str(watchdog), "--dcpx-out", str(path)],
                                       stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path)
        started.append(process)
        deadline = time.monotonic() + 120
        while not path.is_file() and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert path.is_file(), (tmp_path / f"served_{len(started) - 1}.log").read_text()
        time.sleep(0.2)                 # the DCPX is written just before the slave's loop starts
        return SimpleNamespace(dcpx=path, port=dcpx.read(path).port, process=process)

    yield start
    for process in started:
        process.terminate()
        process.wait(10)


def fmu_in_initialization(path, instance_name):
    """(fmpy FMU2Slave of the FMU at `path` in Initialization Mode, its Real inputs, its Real outputs)."""
    import zipfile

    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(path))
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    folder = Path(tempfile.mkdtemp(prefix=f"{Path(path).stem}.{instance_name}.", dir=Path(path).parent))
    zipfile.ZipFile(path).extractall(folder)          # a folder of its own: fmu_dir is shared by the workers
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(folder), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=instance_name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    return fmu, inputs, outputs


def outputs_when_each_input_changes(fmu, inputs, outputs, perturb):
    """{input name: [(output name, value before, value after the input is set to perturb(start))]}; each
    input is set back afterwards."""
    seen = {}
    for var in inputs:
        start = fmu.getReal([var.valueReference])[0]
        before = fmu.getReal([o.valueReference for o in outputs])
        fmu.setReal([var.valueReference], [perturb(start)])
        after = fmu.getReal([o.valueReference for o in outputs])
        fmu.setReal([var.valueReference], [start])
        seen[var.name] = [(o.name, b, a) for o, b, a in zip(outputs, before, after)]
    return seen


def vehicle_depth(steps, h):
    """z of our vehicle after `steps` steps in this process (the in-process slave, zero inputs)."""
    from fmus.vehicle.slave import Vehicle
    slave = Vehicle(instance_name="reference", resources=None)
    slave.setup_experiment(0.0, None, None)
    slave.enter_initialization_mode()
    slave.exit_initialization_mode()
    for k in range(steps):
        slave.do_step(k * h, h)
    return slave.get_real([next(r["vr"] for r in slave.describe() if r["name"] == "z")])[0]
