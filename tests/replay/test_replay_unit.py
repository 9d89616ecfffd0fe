"""A scenario's `replay:` unit (cosim/replay.py): in-process and as a Replay FMU with identical results, the
FMU valid and runnable in plain fmpy, built once per data file and options, connected, converted and
recorded like any unit, and every mistake reported at the scenario's line and the data file's line."""
import zipfile

import numpy as np
import pytest

from conftest import ROOT, write_scenario
from cosim.errors import CosimError
from cosim.replay import replay_key, resolve
from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import build_system

pytestmark = pytest.mark.xdist_group("replay_fmus")      # the module's FMUs are built once, by one worker

DATA = "time,q_1,q_2,qd_1\n0,0,5,1\n0.1,1,5,1\n0.2,4,6,2\n0.3,9,6,3\n0.4,16,7,4\n"

SCENARIO = """\
step: 0.05
stop: 0.5
units:
  joints:
    replay: data/joints.csv
    hold: {hold}
    time_offset: {offset}
    units: {{q_*: rad, qd_1: rad/s}}
"""


def scenario(tmp_path, text=None, data=DATA, hold="linear", offset=0.0, name="joints.csv"):
    (tmp_path / "data").mkdir(exist_ok=True)
    (tmp_path / "data" / name).write_text(data)
    return write_scenario(tmp_path, text or SCENARIO.format(hold=hold, offset=offset))


def run(path, mode, fmu_dir, tmp_path):
    system = build_system(load(path), mode=mode, fmu_dir=fmu_dir)
    out = tmp_path / f"{mode}.csv"
    result = run_system(system, out)
    assert result.complete, result.error
    return out.read_text(), system


def columns(text):
    lines = [line.split(",") for line in text.strip().splitlines()]
    return {name: np.array([float(row[i]) for row in lines[1:]]) for i, name in enumerate(lines[0])}


@pytest.fixture(scope="module")
def shared_fmus(tmp_path_factory):
    """One folder of Replay FMUs for the module: a file and options built once serve every test."""
    return tmp_path_factory.mktemp("replay_fmus")


@pytest.mark.parametrize("hold, offset", [("linear", 0.0), ("zoh", 0.0), ("linear", 0.125), ("zoh", -0.1)])
def test_in_process_and_fmu_runs_are_identical_and_replay_the_rows(tmp_path, shared_fmus, hold, offset):
    """The options given as the FMU's parameters (the unit keys' defaults baked in: one FMU for all four)."""
    path = scenario(tmp_path)
    path.write_text(path.read_text() + f"    parameters: {{hold: {hold}, time_offset: {offset}}}\n")
    in_process, _ = run(path, "in-process", shared_fmus, tmp_path)
    through_fmu, system = run(path, "fmu", shared_fmus, tmp_path)
    assert system.units["joints"].adapter == "FmuUnit"
    assert in_process == through_fmu
    got = columns(in_process)
    t = got["time"]
    tau = t - offset
    times = np.array([0.0, 0.1, 0.2, 0.3, 0.4])
    q_1 = times ** 2 * 100
    if hold == "linear":
        expected = np.interp(tau, times, q_1)
    else:
        expected = q_1[np.clip(np.searchsorted(times, tau + 1e-9, side="right") - 1, 0, None)]
    assert got["joints.q_1"] == pytest.approx(expected, abs=1e-12)
    assert got["joints.in_range"].tolist() == [1.0 if -1e-9 <= x <= 0.4 + 1e-9 else 0.0 for x in tau]


def test_the_replay_fmu_is_valid_runs_in_fmpy_and_lists_its_columns(tmp_path, shared_fmus):
    from click.testing import CliRunner
    from fmpy import read_model_description, simulate_fmu

    from cosim.build import validate
    from cosim.cli import main

    path = scenario(tmp_path)
    system = build_system(load(path), mode="fmu", fmu_dir=shared_fmus)
    fmu = system.units["joints"].path
    assert fmu.parent == shared_fmus / "replay" and fmu.name.startswith("joints-")
    assert validate(fmu) == []
    md = read_model_description(str(fmu), validate=True)
    units = {v.name: v.unit for v in md.modelVariables}
    assert units == {"time_offset": "s", "hold": None, "q_1": "rad", "q_2": "rad", "qd_1": "rad/s", "in_range": "1"}
    assert {"resources/replay.json", "resources/replay_data.csv"} <= set(zipfile.ZipFile(fmu).namelist())
    result = simulate_fmu(str(fmu))                     # its default experiment: the table's span and step
    assert result["time"][-1] == pytest.approx(0.4)
    assert result["q_1"].tolist() == pytest.approx([0.0, 1.0, 4.0, 9.0, 16.0])
    listing = CliRunner().invoke(main, ["info", str(fmu)])
    assert listing.exit_code == 0, listing.output
    assert "q_1            [rad]" in listing.output and "qd_1           [rad/s]" in listing.output
    for unit in system.units.values():
        unit.terminate()


@pytest.mark.slow
def test_the_fmu_is_built_once_per_data_file_and_options(tmp_path):
    path = scenario(tmp_path)

    def fmu_of(path):
        system = build_system(load(path), mode="fmu", fmu_dir=tmp_path / "fmus")
        return system.units["joints"].path

    first = fmu_of(path)
    stamp = first.stat().st_mtime_ns
    assert fmu_of(path) == first and first.stat().st_mtime_ns == stamp          # reused
    (tmp_path / "data" / "joints.csv").write_text(DATA.replace("16,7,4", "16,7,5"))
    assert fmu_of(path) != first
    _, _, baked = resolve(load(path), "joints", load(path).spec.units["joints"])
    assert replay_key(baked, "data") != replay_key(dict(baked, hold="zoh"), "data") != replay_key(baked, "other")


def test_wildcards_conversions_and_two_replays_of_one_file(tmp_path):
    """`log.* -> thrusters.*` connects the columns that have an input of their name (in rad/s, converted to
    the bank's rpm); in_range has none and is left out."""
    data = "time,n_ref_1,n_ref_2,extra\n0,10,20,0\n1,10,20,0\n"
    text = """\
step: 0.1
stop: 0.5
units:
  log:
    replay: data/n.csv
    units: {n_ref_*: rad/s}
  again:
    replay: data/n.csv
    units: {n_ref_*: rad/s}
    parameters: {time_offset: 0.2}      # the same FMU as log's, another instance with its own options
  thrusters:
    builtin: thrusters
    inputs: {n_ref_*: 0.0}
connections:
  - log.* -> thrusters.*
output:
  record: [log.*, again.*, thrusters.n_ref_*]
"""
    path = scenario(tmp_path, text, data, name="n.csv")
    system = build_system(load(path), mode="in-process")
    assert [(c.src_var.name, c.dst_var.name, c.factor) for c in system.connections] == [
        ("n_ref_1", "n_ref_1", pytest.approx(60 / (2 * np.pi))), ("n_ref_2", "n_ref_2", pytest.approx(60 / (2 * np.pi)))]
    out, _ = run(path, "in-process", None, tmp_path)
    got = columns(out)
    assert got["thrusters.n_ref_1"].tolist() == pytest.approx([10 * 60 / (2 * np.pi)] * 6)
    assert got["again.in_range"].tolist() == [0.0, 0.0, 1.0, 1.0, 1.0, 1.0]
    # the two Replay FMUs of one file in one process, each with its own options
    path.write_text(text.partition("  thrusters:")[0] + "output:\n  record: [log.*, again.*]\n")
    through_fmu, system = run(path, "fmu", tmp_path / "fmus", tmp_path)
    assert [unit.adapter for unit in system.units.values()] == ["FmuUnit", "FmuUnit"]
    assert through_fmu == run(path, "in-process", None, tmp_path)[0]
    assert columns(through_fmu)["again.in_range"].tolist() == [0.0, 0.0, 1.0, 1.0, 1.0, 1.0]


def test_a_recorded_log_at_the_step_replays_the_run_bit_for_bit(tmp_path):
    """HIL playback: the rpm references an observer gave, recorded in a results CSV and replayed with zero-
    order hold into the thruster bank alone (Gauss-Seidel, the log first), give the bank's thrust exactly."""
    original = write_scenario(tmp_path, """\
step: 0.01
stop: 1.0
algorithm: {type: gauss-seidel}
units:
  allocation:
    builtin: observer
    inputs: {tau_d_X: 0.0, tau_d_Y: 0.0, tau_d_K: 0.0, tau_d_M: 0.0, tau_d_N: 0.0, tau_d_Z: 0.0}
  thrusters:
    builtin: thrusters
connections:
  - allocation.n_ref_* -> thrusters.n_ref_*
events:
  - {at: 0.2, set: allocation.tau_d_X, value: 10.0}
  - {at: 0.5, ramp: allocation.tau_d_Z, to: -5.0, duration: 0.3}
output:
  record: [allocation.n_ref_*, thrusters.tau_*]
""", "original.yaml")
    result = run_system(build_system(load(original), mode="in-process"), tmp_path / "original.csv")
    assert result.complete
    replayed = write_scenario(tmp_path, """\
step: 0.01
stop: 1.0
algorithm: {type: gauss-seidel}
units:
  log:
    replay: original.csv
    hold: zoh
    units: {allocation.n_ref_*: rpm}
  thrusters:
    builtin: thrusters
connections:
  - log.allocation.n_ref_* -> thrusters.n_ref_*
output:
  record: [thrusters.tau_*]
""", "replayed.yaml")
    result = run_system(build_system(load(replayed), mode="in-process"), tmp_path / "replayed.csv")
    assert result.complete
    a, b = columns((tmp_path / "original.csv").read_text()), columns((tmp_path / "replayed.csv").read_text())
    assert np.abs(a["thrusters.tau_X"]).max() > 1.0
    for name in (f"thrusters.tau_{axis}" for axis in "XYZKMN"):
        assert np.array_equal(a[name], b[name]), name


def error_of(path, mode="in-process", tmp_path=None):
    with pytest.raises(CosimError) as info:
        system = build_system(load(path), mode=mode, fmu_dir=tmp_path)
        from cosim.diagnose import initialise
        initialise(system)
    return str(info.value)


def test_a_missing_data_file_is_an_error_at_the_scenario_line(tmp_path):
    path = write_scenario(tmp_path, SCENARIO.format(hold="linear", offset=0.0))
    assert error_of(path).startswith(f"{path}:5: units.joints.replay: the data file "
                                     f"'{tmp_path / 'data' / 'joints.csv'}' does not exist")


def test_a_bad_data_file_names_the_scenario_line_and_the_data_line(tmp_path):
    path = scenario(tmp_path, data=DATA.replace("0.3,9", "0.15,9"))
    assert error_of(path).startswith(f"{path}:5: units.joints.replay: {tmp_path / 'data' / 'joints.csv'}:5: time "
                                     "goes back: time = 0.15 s after 0.2 s at line 4")
    path = scenario(tmp_path, data=DATA.replace("0.3,9", "0.3,nan"))
    assert f"{tmp_path / 'data' / 'joints.csv'}:5: q_1 = nan" in error_of(path)


@pytest.mark.parametrize("change, said", [
    (("hold: linear", "hold: cubic"), ":6: units.joints.hold: Input should be 'linear' or 'zoh'"),
    (("hold: linear", "holds: zoh"), ":6: units.joints.holds: unknown key 'holds': did you mean 'hold'"),
    (("replay: data/joints.csv", "builtin: reference"), ":4: units.joints: `hold` is a key of a `replay:` unit"),
    (("time_offset: 0.0", "time_column: t"), ":7: units.joints.time_column: "),
    (("qd_1: rad/s", "qd_1: rad/sec"), ":8: units.joints.units.qd_1: 'rad/sec' (joints.qd_1) is not a unit"),
    (("qd_1: rad/s", "qd_2: rad/s"), ":8: units.joints.units.qd_2: unit 'joints' has no Real variable 'qd_2'"),
    (("time_offset: 0.0", "time_offset: 0.0\n    max_gap: 0.01"), ":8: units.joints.max_gap: "),
    (("time_offset: 0.0", "time_offset: 0.0\n    parameters: {hold: cubic}"),
     ":8: units.joints.parameters.hold: unit 'joints' refused it"),
])
def test_a_bad_replay_key_is_an_error_at_its_line(tmp_path, change, said):
    path = scenario(tmp_path)
    path.write_text(path.read_text().replace(*change))
    assert said in error_of(path)


def test_a_spec_dumped_and_validated_again_is_the_same_spec(tmp_path):
    """Only the replay keys a scenario gives count: a dump (every key, the defaults too) validates again, for a
    replay unit and for the others (the tests that edit a shipped scenario as a dict do so)."""
    from cosim.scenario import ScenarioSpec
    for spec in (load(scenario(tmp_path)).spec, load(ROOT / "scenarios" / "sampling_1kg_arm.yaml").spec):
        again = ScenarioSpec.model_validate(spec.model_dump())
        assert again == spec
        assert [u.replay_options() for u in again.units.values()] == [u.replay_options() for u in spec.units.values()]
    assert load(scenario(tmp_path)).spec.units["joints"].replay_options() == \
        {"time_column": "time", "hold": "linear", "time_offset": 0.0, "max_gap": None}


def test_a_column_without_a_unit_connected_to_one_with_a_unit_is_refused(tmp_path):
    text = SCENARIO.format(hold="linear", offset=0.0).replace("qd_1: rad/s", "q_2: rad") + """\
  thrusters:
    builtin: thrusters
    inputs: {n_ref_*: 0.0}
connections:
  - joints.qd_1 -> thrusters.n_ref_1
"""
    message = error_of(scenario(tmp_path, text))
    assert "joints.qd_1 declares no unit but thrusters.n_ref_1 is in 'rpm'" in message
    assert "units.joints what unit its values are in, in one line: `units: {qd_*: rpm}`" in message


def test_a_run_beyond_the_table_warns(tmp_path):
    path = scenario(tmp_path, offset=0.2)
    system = build_system(load(path), mode="in-process")
    assert system.warnings == [
        "unit 'joints': the run reads joints.csv over [-0.2, 0.3] s of its time (t - time_offset, time_offset = "
        "0.2 s) but the table covers [0, 0.4] s: outside it the end samples are held and joints.in_range is 0"]
    path.write_text(path.read_text().replace("stop: 0.5", "stop: 0.2").replace("time_offset: 0.2", "time_offset: 0"))
    assert build_system(load(path), mode="in-process").warnings == []
