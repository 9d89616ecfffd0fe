"""Shared fixtures: the project's FMUs built once per session, small third-party test FMUs, and a DCP slave
serving one of our units in a thread (tests/dcp/)."""
import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = Path(__file__).resolve().parent / "fixtures"


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """Every catalogue unit built into a fresh folder (checks the build pipeline on the way)."""
    from cosim.build import build_all
    out = tmp_path_factory.mktemp("fmus")
    build_all(out)
    return out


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


def fmu_in_initialization(path, instance_name):
    """(fmpy FMU2Slave of the FMU at `path` in Initialization Mode, its Real inputs, its Real outputs)."""
    import zipfile

    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(path))
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    folder = Path(path).with_suffix(f".{instance_name}")
    if not folder.exists():
        zipfile.ZipFile(path).extractall(folder)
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

