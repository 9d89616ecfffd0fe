"""Two committed development trials (tests/data/hinsdale, MIT) replayed through the master: the command's
files, the replay's initial state and joints, the closed-form trim against cosim's numerical one, the
step's convergence, and the set's guard."""
import json
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from cosim.cli import main
from cosim.errors import CosimError
from cosim.scenario import load
from cosim.system import build_system
from cosim.trim import solve
from validation.evaluate import authors_attitude, measured_attitude
from validation.run import simulate
from validation.sets import require_dev, resolve
from validation.statics import arm_moment_vector, arm_model, trim_angles, vehicle_moment_vector
from validation.trial_scenario import ARM_DATA, trial_scenario, vehicle_data
from validation.trials import load_trial

pytestmark = pytest.mark.slow          # a minute or more with its fixtures (conftest.py)

DATA = Path(__file__).resolve().parent.parent / "data" / "hinsdale"
TRIALS = ("_alt_011-1", "012-3")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("validation")
    result = CliRunner().invoke(main, ["validate", "hinsdale", str(DATA), "--trials", ",".join(TRIALS),
                                       "--out", str(out), "--workers", "2"])
    assert result.exit_code == 0, result.output
    return out, json.loads((out / "report.json").read_text())


def test_validate_writes_a_csv_figure_and_report_per_trial(report):
    out, data = report
    assert [r["id"] for r in data["trials"]] == list(TRIALS)
    for trial_id in TRIALS:
        header = (out / f"{trial_id}.csv").read_text().split("\n", 1)[0].split(",")
        assert header[0] == "time" and "vehicle.theta" in header and "manipulator.q_1" in header
        assert (out / f"{trial_id}.png").stat().st_size > 10_000
    assert "| _alt_011-1 |" in (out / "report.md").read_text()


def test_the_replay_is_on_the_trials_clock_and_starts_from_the_measured_attitude(report):
    out, _ = report
    trial = load_trial(DATA, "012-3")
    rows = np.loadtxt(out / "012-3.csv", delimiter=",", skiprows=1)
    header = (out / "012-3.csv").read_text().split("\n", 1)[0].split(",")
    assert rows[0, 0] == pytest.approx(np.ceil(trial.mocap.t[0] / 0.02) * 0.02)
    assert rows[-1, 0] <= trial.mocap.t[-1]
    phi, theta = measured_attitude(trial)(rows[:1, 0])
    assert np.degrees(abs(rows[0, header.index("vehicle.theta")] - theta[0])) < 0.05
    assert np.degrees(abs(rows[0, header.index("vehicle.phi")] - phi[0])) < 0.05


def test_the_arm_follows_the_recorded_joints(report):
    _, data = report
    for record in data["trials"]:
        assert record["joints"]["rms_deg"] < 0.1          # the record itself, through its samples
        assert record["joints"]["max_deg"] < 0.5


def test_the_authors_simulation_is_read_from_its_state_not_its_imu_columns(report):
    _, data = report
    record = data["trials"][0]
    trial = load_trial(DATA, "_alt_011-1")
    t = trial.authors_sim.t
    phi, theta = authors_attitude(trial.authors_sim, t)
    assert np.allclose(theta, -trial.authors_sim.qs[:, 1]) and np.allclose(phi, trial.authors_sim.qs[:, 0])
    # their file's roll/pitch columns sit on the motion capture far closer than any simulation here does
    m_phi, m_theta = measured_attitude(trial)(t)
    imu_pitch = np.sqrt(np.mean(np.degrees(-trial.authors_sim.pitch - m_theta) ** 2))
    assert imu_pitch < 0.5 * record["theirs"]["pitch_rmse"]


def test_the_closed_form_trim_is_cosims_numerical_trim(tmp_path):
    trial = load_trial(DATA, "012-3")
    path = trial_scenario(trial, tmp_path)
    system = build_system(load(path), mode="in-process")
    numerical = solve(system.scenario, system.units, system.start_values, system.connections)
    from fmus.manipulator.data import load_parameters

    vehicle = vehicle_data()
    arm_values = dict(load_parameters(ARM_DATA), rho=vehicle["rho"], g=vehicle["g"])
    q0 = [v for var, v in system.start_values["manipulator"] if var.name.startswith("q_") and var.name.endswith("_0")]
    d = vehicle_moment_vector(vehicle) + arm_moment_vector(arm_model(arm_values), np.array(q0), vehicle["rho"],
                                                           vehicle["g"])
    phi, theta = trim_angles(d)
    assert phi == pytest.approx(numerical.phi, abs=1e-9) and theta == pytest.approx(numerical.theta, abs=1e-9)
    for unit in system.units.values():
        unit.terminate()


def test_halving_the_step_changes_the_replay_by_little(tmp_path):
    trial = load_trial(DATA, "012-3")
    runs = {}
    for step in (0.02, 0.01):
        columns, rows = simulate(trial, tmp_path / str(step), step=step, csv=False)
        runs[step] = (rows[:, 0], rows[:, columns.index("vehicle.theta")])
    coarse = np.interp(runs[0.01][0], *runs[0.02])
    assert np.degrees(np.sqrt(np.mean((coarse - runs[0.01][1]) ** 2))) < 0.05


def test_identification_refuses_held_out_trials():
    assert resolve(DATA, "_alt_011-1,012-3") == ["_alt_011-1", "012-3"]
    with pytest.raises(CosimError, match="held out"):
        require_dev(["_alt_011-1", "007-1"])
    with pytest.raises(CosimError, match="no trial 999-9"):
        resolve(DATA, "999-9")


def test_a_trial_replays_bit_for_bit_through_the_fmus(tmp_path, fmu_dir):
    """The trial's scenario with its replay, manipulator and vehicle as FMUs (the Replay FMU built for
    its joint table) gives the in-process run's numbers."""
    from cosim.runner import run_system

    trial = load_trial(DATA, "012-3")
    path = trial_scenario(trial, tmp_path)
    text = path.read_text()
    start = float(re.search(r"^start: (.*)$", text, flags=re.M).group(1))
    path.write_text(re.sub(r"^stop: .*$", f"stop: {start + 3.0}", text, flags=re.M))     # 3 s of it
    rows = {}
    for mode in ("in-process", "fmu"):
        result = run_system(build_system(load(path), mode=mode, fmu_dir=fmu_dir), None, timing=False)
        assert result.complete, result.error
        rows[mode] = result.rows
    assert rows["fmu"].shape == rows["in-process"].shape and np.array_equal(rows["fmu"], rows["in-process"])


def test_a_trial_that_cannot_be_read_fails_alone_and_the_others_are_reported(tmp_path):
    import shutil

    data = tmp_path / "data"
    shutil.copytree(DATA, data)
    mocap = data / "hinsdale-data-2023" / "traj012-3_mocap.csv"
    lines = mocap.read_text().splitlines()
    lines[7] = lines[7].replace(lines[7].split(",")[1], "1.2.3", 1)
    mocap.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["validate", "hinsdale", str(data), "--trials", ",".join(TRIALS),
                                       "--out", str(out), "--workers", "2", "--no-figures"])
    assert result.exit_code == 2 and "1 trial(s) failed: 012-3" in result.output
    records = {r["id"]: r for r in json.loads((out / "report.json").read_text())["trials"]}
    assert records["_alt_011-1"]["status"] == "ok"
    assert records["012-3"]["status"] == "failed" and "traj012-3_mocap.csv:8: not a number" in records["012-3"]["error"]
    assert (out / "_alt_011-1.csv").exists()
