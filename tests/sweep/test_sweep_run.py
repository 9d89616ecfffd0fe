"""A tiny sweep (3 short cases of the 1 kg mission, one of them failing) on a local cluster of 2 workers:
its table, a case against a standalone `python -m cosim run`, and resuming."""
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from conftest import ROOT
from cosim.sweep import read_table, run_sweep
from cosim.sweep.table import flatten

pytestmark = pytest.mark.xdist_group("sweep_run")   # one worker: the sweep of `tiny` (its own Dask cluster), run once

TINY = f"""\
name: tiny
base: {ROOT / "scenarios" / "sampling_1kg.yaml"}
set:
  stop: 3.0                                   # a short stretch of the mission
  events[vehicle.payload_mass].at: 1.5
combine: zip
grid:
  payload_kg: {{key: "events[vehicle.payload_mass].value", values: [0.5, 1.0, 1.0]}}
  rho_p: {{key: units.vehicle.parameters.rho_p, values: [2700.0, 2700.0, 0.0]}}   # 0: refused at initialisation
series: true
plots:
  - {{metric: pickups.0.peak_heave_deviation_m, x: payload_kg}}
"""


def _sweep(folder, fmu_dir):
    path = folder / "tiny.yaml"
    path.write_text(TINY + f"output: {folder / 'out'}\n")
    lines = []
    table = run_sweep(path, workers=2, fmu_dir=fmu_dir, echo=lines.append)
    return path, table, lines


@pytest.fixture(scope="module")
def tiny(tmp_path_factory, fmu_dir):
    return _sweep(tmp_path_factory.mktemp("tiny"), fmu_dir)


def test_every_case_has_a_row_and_the_failing_one_its_error(tiny):
    path, table, lines = tiny
    rows = table.to_pylist()
    assert [(r["case"], r["payload_kg"], r["rho_p"], r["status"]) for r in rows] == [
        (0, 0.5, 2700.0, "ok"), (1, 1.0, 2700.0, "ok"), (2, 1.0, 0.0, "failed")]
    assert any(line == "cluster: 2 workers" for line in lines)
    assert all(r["error"] is None and r["simulated_s"] == 3.0 for r in rows[:2])
    assert rows[0]["pickups.0.peak_heave_deviation_m"] < rows[1]["pickups.0.peak_heave_deviation_m"]
    assert "rho_p must be positive" in rows[2]["error"]
    assert rows[2]["pickups.0.peak_heave_deviation_m"] is None
    out = path.parent / "out"
    assert read_table(out / "table.csv").column("status").to_pylist() == ["ok", "ok", "failed"]
    assert (out / "pickups.0.peak_heave_deviation_m_vs_payload_kg.png").is_file()


def test_a_case_equals_a_standalone_run_of_its_resolved_scenario(tiny, fmu_dir, tmp_path):
    path, table, _ = tiny
    row = table.to_pylist()[1]
    out = path.parent / "out"
    alone = tmp_path / "alone.csv"
    subprocess.run([sys.executable, "-m", "cosim", "run", str(out / "cases" / f"{row['key']}.yaml"), "-o", str(alone),
                    "--fmu-dir", str(fmu_dir), "--no-progress"], check=True, cwd=ROOT, capture_output=True)
    assert (out / "series" / f"{row['key']}.csv").read_bytes() == alone.read_bytes()
    metrics = flatten(json.loads(alone.with_suffix(".meta.json").read_text())["summary"]["metrics"])
    assert metrics and all(row[name] == value for name, value in metrics.items())


def test_a_case_after_a_failed_case_in_the_same_warm_worker_equals_a_standalone_run(fmu_dir, tmp_path):
    """One worker runs the failing case first, then a good one, in the same process (its units in process,
    the kernels and imports kept): the good case's CSV is byte for byte a fresh `cosim run` of its scenario."""
    text = TINY.replace("values: [0.5, 1.0, 1.0]", "values: [1.0, 0.5]").replace(
        "values: [2700.0, 2700.0, 0.0]", "values: [0.0, 2700.0]")
    path = tmp_path / "after_failure.yaml"
    path.write_text(text + f"output: {tmp_path / 'out'}\n")
    lines = []
    table = run_sweep(path, workers=1, fmu_dir=fmu_dir, echo=lines.append, dashboard=":0")
    rows = table.to_pylist()
    assert [r["status"] for r in rows] == ["failed", "ok"]
    assert any(line.startswith("cluster: 1 worker, dashboard http://") for line in lines)   # asked for
    assert any(line.startswith("cost: 2 cases in") and "cases per minute" in line for line in lines)
    assert rows[1]["setup_s"] < rows[1]["loop_s"] < rows[1]["wall_s"]
    case = tmp_path / "out" / "cases" / f"{rows[1]['key']}.yaml"
    assert "mode: in-process" in case.read_text()                     # warm: the project's units in process
    alone = tmp_path / "alone.csv"
    subprocess.run([sys.executable, "-m", "cosim", "run", str(case), "-o", str(alone), "--fmu-dir", str(fmu_dir),
                    "--no-progress"], check=True, cwd=ROOT, capture_output=True)
    assert (tmp_path / "out" / "series" / f"{rows[1]['key']}.csv").read_bytes() == alone.read_bytes()


def test_a_rerun_skips_the_finished_cases(tiny, fmu_dir, tmp_path):
    path, table, _ = tiny
    folder = tmp_path / "again"
    shutil.copytree(path.parent / "out", folder / "out")
    records = folder / "out" / "records"
    first = records / f"{table.column('key')[0]}.json"
    first.unlink()
    kept = {p: p.stat().st_mtime_ns for p in records.glob("*.json")}
    again, rerun, lines = _sweep(folder, fmu_dir)
    assert any("3 cases, 2 already done, 1 to run" in line for line in lines)
    assert all(p.stat().st_mtime_ns == mtime for p, mtime in kept.items())
    timing = ["wall_s", "setup_s", "loop_s"]
    assert rerun.drop_columns(timing).equals(table.drop_columns(timing))
    _, third, lines = _sweep(folder, fmu_dir)
    assert any("3 cases, 3 already done, 0 to run" in line for line in lines)
    assert not any(line.startswith("cluster") for line in lines)


def test_plot_sweep_draws_lines_and_heat_maps_and_names_a_missing_column(tiny, tmp_path):
    from click.testing import CliRunner
    from cosim.cli import main

    table = tiny[0].parent / "out" / "table.parquet"
    metric = "pickups.0.peak_heave_deviation_m"
    for extra in (["--by", "rho_p", "--hline", "0.04"], ["-y", "rho_p"]):
        out = tmp_path / f"{extra[0]}.png"
        result = CliRunner().invoke(main, ["plot-sweep", str(table), "-m", metric, "-x", "payload_kg", "-o", str(out),
                                           *extra])
        assert result.exit_code == 0 and out.stat().st_size > 10_000, result.output
    result = CliRunner().invoke(main, ["plot-sweep", str(table), "-m", "peak_heave", "-x", "payload_kg"])
    assert result.exit_code == 2 and "the table has no column 'peak_heave' (the metric)" in result.output


def test_ctrl_c_in_a_sweep_is_one_line_with_what_was_kept(fmu_dir, tmp_path, request):
    """A terminal's Ctrl-C reaches the whole process group, workers included: the workers ignore it (their
    preload), the sweep's process cancels the cases, keeps what finished and says so in one line."""
    import os
    import signal
    import time

    path = tmp_path / "long.yaml"
    path.write_text(TINY.replace("stop: 3.0", "stop: 140.0") + f"output: {tmp_path / 'out'}\n")   # series kept
    # the workers' case folders (tempfile), watched below; a short path, since the workers' forkserver
    # puts its socket there and AF_UNIX paths end at 107 bytes (a deep tmp_path exceeds it)
    work = Path(tempfile.mkdtemp(prefix="uvms-sweep-"))
    request.addfinalizer(lambda: shutil.rmtree(work, ignore_errors=True))
    # the sweep starts with Ctrl-C at its default, as a shell starts it, whatever this test process inherited
    # or was left with (a child inherits an ignored SIGINT, and Python then never raises KeyboardInterrupt)
    process = subprocess.Popen([sys.executable, "-m", "cosim", "sweep", str(path), "--fmu-dir", str(fmu_dir),
                                "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=ROOT, start_new_session=True, env=dict(os.environ, TMPDIR=str(work)),
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    for line in process.stdout:                      # the cluster is up
        if line.startswith("cluster:"):
            break
    deadline = time.monotonic() + 60.0               # a case is running: its series is open as <file>.part
    while not any(work.glob("uvms-case-*/*.part")) and time.monotonic() < deadline:   # (the whole mission,
        time.sleep(0.01)                                                               # about a second)
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err and "WARNING" not in err
    last = err.strip().splitlines()[-1]              # the case refused at initialisation may be done already
    assert last.startswith(("interrupted with 0 of 3 cases done, kept in", "interrupted with 1 of 3 cases done, kept in"))
