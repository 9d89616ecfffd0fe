"""`python -m cosim host-env`: the environment a non-Python FMI host needed before our FMUs carried the
shim (tests/cosim/test_shim.py runs them with none); still right for any pythonfmu FMU, checked with a C host."""
import os
import shlex
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from click.testing import CliRunner

from conftest import vehicle_depth
from cosim import build
from cosim.catalog import CATALOG
from cosim.cli import main

HOST_C = Path(__file__).resolve().parent.parent / "fixtures" / "fmi_host.c"   # returns from main: exit handlers run


def host_env():
    result = CliRunner().invoke(main, ["host-env"])
    assert result.exit_code == 0, result.output
    env = {}
    for line in result.output.splitlines():
        word, assignment = shlex.split(line)
        assert word == "export"
        name, _, value = assignment.partition("=")
        env[name] = value
    return env


def test_host_env_prints_libpython_the_base_prefix_and_site_packages():
    import numpy
    env = host_env()
    assert list(env) == ["LD_PRELOAD", "PYTHONHOME", "PYTHONPATH"]
    assert Path(env["LD_PRELOAD"]).is_file() and Path(env["LD_PRELOAD"]).name.startswith("libpython3")
    assert env["PYTHONHOME"] == sys.base_prefix
    assert str(Path(numpy.__file__).parent.parent) in env["PYTHONPATH"].split(":")


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler for the non-Python host")
def test_a_c_host_runs_our_vehicle_fmu_in_that_environment_and_not_with_the_venv_as_home(tmp_path, fmu_dir):
    from fmpy import read_model_description
    host = tmp_path / "host"
    subprocess.run(["cc", "-o", str(host), str(HOST_C), "-ldl"], check=True)
    path = build.fmu_path(CATALOG["vehicle"], fmu_dir)
    folder = tmp_path / "vehicle"
    zipfile.ZipFile(path).extractall(folder)
    md = read_model_description(str(path))
    library = folder / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
    vr = next(v.valueReference for v in md.modelVariables if v.name == "z")
    args = [str(host), str(library), md.guid, (folder / "resources").as_uri(), str(vr), "20", "0.01"]
    clean = {"PATH": os.environ["PATH"], "HOME": os.environ.get("HOME", str(tmp_path))}

    run = subprocess.run(args, env={**clean, **host_env()}, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert float(run.stdout) == vehicle_depth(20, 0.01)

    # the venv's parent as PYTHONHOME (the earlier advice) has no standard library: the host fails
    wrong = {**host_env(), "PYTHONHOME": str(Path(sys.prefix).parent)}
    failed = subprocess.run(args, env={**clean, **wrong}, capture_output=True, text=True, timeout=120)
    assert failed.returncode != 0
