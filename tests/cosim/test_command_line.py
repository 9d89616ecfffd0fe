"""The first hour of a user at the command line: overrides without copying a file, results that never
overwrite another scenario's, paths that do not depend on the current folder, a check that initialises the
units, errors that point at the line (or the --set) that caused them, and Ctrl-C as one line."""
import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from cosim.cli import main
from cosim.errors import CosimError
from cosim.paths import PROJECT
from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import build_system
from conftest import ROOT, write_scenario

SHORT = """\
step: 0.01
stop: 1.0
units:
  vehicle:
    builtin: vehicle
    inputs: {tau_X: 1.0, V_c_*: 0.0}
events:
  - {at: 0.5, set: vehicle.payload_mass, value: 1.0}
"""
REALISTIC = ROOT / "scenarios" / "sampling_1kg_realistic.yaml"


def cli(*args, cwd=None):
    """`python -m cosim ARGS` in a fresh process from `cwd`: (exit code, stdout, stderr)."""
    done = subprocess.run([sys.executable, "-m", "cosim", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=300)
    return done.returncode, done.stdout, done.stderr


# -- overrides -------------------------------------------------------------------------------------

def test_overrides_reach_parameters_inputs_and_top_level_keys_as_if_the_file_held_them(tmp_path):
    path = write_scenario(tmp_path, SHORT)
    scenario = load(path, ["stop=0.5", "vehicle.rho=1025", "vehicle.V_c_E=0.2", "vehicle.tau_X=2"])
    assert scenario.spec.stop == 0.5
    system = build_system(scenario, mode="in-process")
    values = {var.name: value for var, value in system.start_values["vehicle"]}
    assert values["rho"] == 1025.0
    assert values["V_c_E"] == 0.2 and values["V_c_N"] == 0.0      # the --set beats the file's pattern
    assert values["tau_X"] == 2.0
    assert scenario.overridden(("units", "vehicle", "inputs", "V_c_E"))   # moved under inputs: as an input


def test_an_input_set_on_the_command_line_overrides_the_files_pattern_for_it(tmp_path):
    scenario = load(REALISTIC, ["controller.F_c_Z=3.5"])
    system = build_system(scenario, mode="in-process")
    values = {var.name: value for var, value in system.start_values["controller"]}
    assert values["F_c_Z"] == 3.5 and values["F_c_X"] == 0.0


@pytest.mark.parametrize("override, message", [
    ("vehicl.rho=1", "'vehicl' is neither a unit of the scenario nor one of its keys"),
    ("vehicle.rhoo=1", "unit 'vehicle' has no variable 'rhoo'"),
    ("vehicle.rho=abc", "rho is a Real variable; 'abc' does not fit"),
    ("stop=", "no value for 'stop'"),
    ("stop", "an override is KEY=VALUE"),
    ("step=-1", "must be > 0, got -1"),
])
def test_a_bad_override_is_reported_at_the_command_line_not_in_the_file(tmp_path, override, message):
    path = write_scenario(tmp_path, SHORT)
    with pytest.raises(CosimError) as caught:
        build_system(load(path, [override]), mode="in-process")
    assert caught.value.where.startswith(f"command line: --set {override}")
    assert message in caught.value.message


def test_a_shorter_stop_leaves_later_events_out_with_a_warning_but_the_files_own_stop_does_not(tmp_path):
    path = write_scenario(tmp_path, SHORT)
    system = build_system(load(path, ["stop=0.3"]), mode="in-process")
    assert system.events == []
    assert any("the event at t = 0.5 s on vehicle.payload_mass is after the stop (0.3 s, stop=0.3): left out" in w
               for w in system.warnings)
    with pytest.raises(CosimError, match="event time 0.5 s is outside the run"):
        build_system(load(write_scenario(tmp_path, SHORT.replace("stop: 1.0", "stop: 0.3"), "own.yaml")),
                     mode="in-process")


def test_default_outputs_carry_the_file_name_and_the_overrides(tmp_path):
    inside = load(REALISTIC, ["stop=2", "controller.K_p[1]=1.2"])
    assert inside.default_output() == PROJECT / "results" / "sampling_1kg_realistic__stop=2__controller.K_p_1_=1.2.csv"
    copy = write_scenario(tmp_path, REALISTIC.read_text(), "my_copy.yaml")
    assert load(copy).default_output() == tmp_path / "results" / "my_copy.csv"
    given = write_scenario(tmp_path, SHORT + "output: {file: out/run.csv}\n", "given.yaml")
    assert load(given).default_output() == tmp_path / "out" / "run.csv"          # relative to the scenario


def test_a_copied_scenario_is_called_by_its_file_name_everywhere_and_an_old_name_key_is_warned(tmp_path):
    copy = write_scenario(tmp_path, "name: sampling_1kg\n" + SHORT, "my_copy.yaml")
    result = CliRunner().invoke(main, ["run", str(copy), "--in-process", "--no-progress"])
    assert result.exit_code == 0, result.output
    assert f"warning: {copy}:1: name: `name: sampling_1kg` is not used: a run is named by its file, 'my_copy'" \
        in result.output
    assert "\nmy_copy: 1 s simulated" in result.output and "sampling_1kg:" not in result.output
    meta = json.loads((tmp_path / "results" / "my_copy.meta.json").read_text())
    from mission.run_info import RunInfo
    assert RunInfo.load(tmp_path / "results" / "my_copy.csv").scenario == "my_copy" == Path(meta["scenario"]).stem
    shipped = [p for p in (ROOT / "scenarios").glob("*.yaml") if "name" in load(p).spec.model_fields_set]
    assert shipped == []                                   # no shipped file carries a name to be copied


def test_a_run_records_its_overrides_and_warns_before_overwriting_another_scenarios_results(tmp_path):
    first = write_scenario(tmp_path, SHORT, "first.yaml")
    second = write_scenario(tmp_path, SHORT, "second.yaml")
    out = tmp_path / "shared.csv"
    runner = CliRunner()
    result = runner.invoke(main, ["run", str(first), "--in-process", "--stop", "0.2", "--set", "vehicle.rho=1020",
                                  "-o", str(out)])
    assert result.exit_code == 0, result.output
    meta = json.loads(out.with_suffix(".meta.json").read_text())
    assert meta["overrides"] == ["vehicle.rho=1020", "stop=0.2"]
    assert meta["scenario"] == str(first.resolve())
    again = runner.invoke(main, ["run", str(first), "--in-process", "--stop", "0.2", "-o", str(out)])
    assert "holds the results of" not in again.output                            # the same scenario: no warning
    other = runner.invoke(main, ["run", str(second), "--in-process", "--stop", "0.2", "-o", str(out)])
    assert f"warning: {out} holds the results of {first.resolve()}" in other.output


@pytest.mark.slow
def test_commands_work_from_any_folder_and_write_nothing_there(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    had_results = (PROJECT / "results").is_dir()
    code, out, err = cli("run", ROOT / "scenarios" / "vehicle_payload.yaml", "--in-process", "--stop", "0.05",
                         cwd=elsewhere)
    assert code == 0, err
    assert f"results: {PROJECT / 'results' / 'vehicle_payload__stop=0.05.csv'}" in out
    code, out, err = cli("interfaces", "--help", cwd=elsewhere)
    assert code == 0 and str(PROJECT / "docs" / "interfaces.md") in out.replace("\n", "").replace(" ", "")
    assert list(elsewhere.iterdir()) == []                                        # no ./build, no ./results
    (PROJECT / "results" / "vehicle_payload__stop=0.05.csv").unlink()
    (PROJECT / "results" / "vehicle_payload__stop=0.05.meta.json").unlink()
    if not had_results:                                   # the checkout as it was
        (PROJECT / "results").rmdir()


# -- check initialises ------------------------------------------------------------------------------

@pytest.mark.slow
def test_check_initialises_the_units_and_points_at_the_value_they_refuse(tmp_path):
    text = REALISTIC.read_text().replace("preset: bluerov2", "preset: bluerov")
    path = write_scenario(tmp_path, text, "typo.yaml")
    line = next(n for n, row in enumerate(text.splitlines(), start=1) if "preset: bluerov" in row)
    code, out, err = cli("check", path, "--in-process")
    assert code == 2
    assert err.startswith(f"error: {path}:{line}: units.navigation.parameters.preset: unit 'navigation' refused it")
    assert "unknown preset 'bluerov'" in err and "Traceback" not in err
    code, _, err = cli("check", write_scenario(tmp_path, SHORT), "--in-process", "--set", "vehicle.rho=0")
    assert code == 2 and "command line: --set vehicle.rho=0: unit 'vehicle' refused it" in err
    code, out, _ = cli("check", write_scenario(tmp_path, SHORT), "--in-process")
    assert code == 0 and out.rstrip().endswith("OK (initialised)")


# -- the scenario file's own errors -----------------------------------------------------------------

def test_a_typo_in_a_key_gets_a_did_you_mean_and_a_missing_key_the_line_of_its_section(tmp_path):
    text = SHORT.replace("stop: 1.0", "stopp: 1.0").replace("inputs:", "inptus:").replace("at: 0.5", "att: 0.5")
    with pytest.raises(CosimError) as caught:
        load(write_scenario(tmp_path, text))
    message = str(caught.value)
    assert ":1: the scenario needs the key 'stop'" in message
    assert ":2: stopp: unknown key 'stopp': did you mean 'stop', 'step'?" in message
    assert ":6: units.vehicle.inptus: unknown key 'inptus': did you mean 'inputs'?" in message
    assert ":8: events.0: needs the key 'at' (time of the event, s)" in message


def test_a_yaml_syntax_error_quotes_the_line_before_where_the_parser_noticed_it(tmp_path):
    text = SHORT.replace("builtin: vehicle", "builtin vehicle")
    with pytest.raises(CosimError) as caught:
        load(write_scenario(tmp_path, text))
    assert caught.value.where.endswith(":6")
    assert "the line before, line 5: `builtin vehicle`, may lack a ':'" in caught.value.message
    with pytest.raises(CosimError) as caught:
        load(write_scenario(tmp_path, SHORT.replace("builtin: vehicle", 'builtin: "vehicle'), "quote.yaml"))
    assert caught.value.where.endswith(":5") and "quoted scalar that starts at line 5" in caught.value.message


# -- Ctrl-C -------------------------------------------------------------------------------------------

def test_ctrl_c_ends_the_run_between_two_steps_and_keeps_what_was_recorded(tmp_path):
    from cosim.observers.observer import Observer

    class SigintAt(Observer):
        def __init__(self):
            self.sent = False

        def step_complete(self, execution, time):
            if time >= 0.1 and not self.sent:
                self.sent = True
                os.kill(os.getpid(), signal.SIGINT)

    system = build_system(load(write_scenario(tmp_path, SHORT)), mode="in-process")
    result = run_system(system, tmp_path / "out.csv", analyses=[lambda recorder: SigintAt()])
    assert isinstance(result.error, KeyboardInterrupt)
    assert result.simulated == pytest.approx(0.1)               # the step after the signal was not begun
    rows = np.array(result.rows)
    assert rows[-1, 0] == pytest.approx(0.1) and len(rows) == 11
    assert (tmp_path / "out.incomplete.csv").is_file()


def test_ctrl_c_in_a_run_through_fmus_is_one_line_not_a_unit_failure(tmp_path, fmu_dir):
    out = tmp_path / "long.csv"
    out.write_text("time\n0.0\n")                               # a complete result of an earlier run
    out.with_suffix(".meta.json").write_text('{"complete": true}\n')
    process = subprocess.Popen([sys.executable, "-m", "cosim", "run", str(ROOT / "scenarios" / "station_keeping_noise.yaml"),
                                "-o", str(out), "--progress", "--fmu-dir", str(fmu_dir)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True,   # Ctrl-C at its default,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))   # as a shell has it
    seen = ""                                                   # the progress bar counts recorded steps:
    while not re.search(r"\| *[1-9]\d*/\d+", seen):               # Ctrl-C once the time loop has run a few
        char = process.stderr.read(1)
        if not char:
            break
        seen += char
    os.killpg(process.pid, signal.SIGINT)                       # as a terminal's Ctrl-C: the whole group
    _, err = process.communicate(timeout=120)
    err = seen + err
    assert process.returncode == 130
    last = err.strip().splitlines()[-1]
    assert last.startswith("interrupted at t = ") and "results so far in" in last
    assert last.endswith(f"; {out}, the complete result of an earlier run, is kept as it was")
    assert "Fatal" not in err and "Traceback" not in err and "KeyboardInterrupt" not in err
    assert (tmp_path / "long.incomplete.csv").is_file()
    assert out.read_text() == "time\n0.0\n" and out.with_suffix(".meta.json").read_text() == '{"complete": true}\n'
    assert json.loads((tmp_path / "long.incomplete.meta.json").read_text())["summary"][
        "earlier_complete_result"] == str(out)


def test_a_paper_symbol_for_a_gain_family_is_answered_with_the_familys_names_and_a_pattern_that_covers_the_file():
    with pytest.raises(CosimError) as caught:
        build_system(load(REALISTIC, ["controller.Gamma_16=1"]), mode="in-process")
    assert "write one ('Gamma[16,1]', 'Gamma[16,2]', ...) or all of them as 'Gamma[16,*]'" in caught.value.hint
    system = build_system(load(REALISTIC, ["controller.K_p[*]=1.0"]), mode="in-process")   # the file sets K_p[1,2,3,5]
    gains = {var.name: value for var, value in system.start_values["controller"] if var.name.startswith("K_p[")}
    assert gains == {f"K_p[{k}]": 1.0 for k in range(1, 7)}


def test_a_pick_up_while_the_path_moves_is_pointed_out_and_one_in_its_pause_is_not():
    from mission.pickup import moving_pickups
    from cosim.system import TICKS_PER_SECOND

    scenario = ROOT / "scenarios" / "sampling_1kg.yaml"
    moving = moving_pickups(build_system(load(scenario, ["events[vehicle.payload_mass].at=40"]), mode="in-process"),
                            TICKS_PER_SECOND)
    assert len(moving) == 1 and "the pick-up at t = 40 s" in moving[0] and "pauses from 60 s to 80 s" in moving[0]
    assert moving_pickups(build_system(load(scenario), mode="in-process"), TICKS_PER_SECOND) == []


def test_a_run_recorded_into_memory_keeps_the_rows_a_file_would_hold_and_writes_nothing(tmp_path):
    from cosim.observers.recorder import read_results

    path = write_scenario(tmp_path, SHORT)
    filed = run_system(build_system(load(path), mode="in-process"), tmp_path / "filed.csv")
    before = set(tmp_path.iterdir())
    memory = run_system(build_system(load(path), mode="in-process"), None, timing=False)
    assert memory.complete and memory.output is None and set(tmp_path.iterdir()) == before
    header, data, _ = read_results(filed.output)
    assert memory.columns == header
    np.testing.assert_array_equal(np.array(memory.rows), data)
    assert memory.unit_time == {} and filed.unit_time                 # timing=False: no doStep timer


def test_a_python_without_the_projects_dependencies_is_told_which_python_to_use():
    # -S: no site-packages, as the system's python in the checkout (issue 31): the module's own message
    process = subprocess.run([sys.executable, "-S", "-m", "cosim", "--help"], capture_output=True, text=True,
                             cwd=ROOT)
    assert process.returncode == 2 and "Traceback" not in process.stderr
    assert process.stderr.startswith(f"error: this Python ({sys.executable}) lacks ")
    assert "`.venv/bin/python -m cosim ...`, or `source .venv/bin/activate`" in process.stderr
