"""Issue 19: a unit check that cannot be fooled. A third-party thruster bank that declares no units (as
pythonfmu 0.7 writes it) and speaks rad/s where the project speaks rpm is refused until the scenario
says what its variables are in (`units:`) or that they take the other end's unit (`assume_units:`);
every conversion applied is listed in the run's output and in the sidecar."""
import json
import math
import re

import numpy as np
import pytest
from click.testing import CliRunner

from cosim.cli import main
from cosim.errors import CosimError
from cosim.scenario import load
from cosim.connections import conversion, conversions, unit_notes
from cosim.system import build_system
from cosim.units import Variable
from mission import run_mission
from conftest import FIXTURES, ROOT, write_scenario

N_REF = "allocation.n_ref_* -> thrusters.n_ref_*"
TAU_UNITS = "{tau_X: N, tau_Y: N, tau_Z: N, tau_K: N.m, tau_M: N.m, tau_N: N.m}"


@pytest.fixture(scope="module")
def bare_thrusters(tmp_path_factory):
    """tp_thrusters' bank (rad/s) built with plain pythonfmu: its modelDescription.xml declares no unit."""
    from pythonfmu.builder import FmuBuilder
    return FmuBuilder.build_FMU(FIXTURES / "bare_thrusters.py", dest=tmp_path_factory.mktemp("bare"),
                                project_files=[FIXTURES / "tp_thrusters.py"])


def mission_text(fmu, extra=""):
    """The 2.25 kg mission's scenario, 30 s without the pick-up, the project's thruster bank swapped for
    the FMU `fmu` with the unit keys `extra` (YAML lines under it)."""
    text = (ROOT / "scenarios" / "sampling_2p25kg.yaml").read_text()
    text = text.replace("stop: 120.0", "stop: 30.0").replace("    builtin: thrusters\n", f"    fmu: {fmu}\n{extra}")
    text = re.sub(r"events:\n.*\n", "", text)
    return re.sub(r"  record: .*", "  record: [reference.*, vehicle.*, allocation.n_ref_1, thrusters.n_1]", text)


def line_of(text, fragment):
    return next(i for i, line in enumerate(text.splitlines(), start=1) if fragment in line)


def refusal(tmp_path, text):
    path = write_scenario(tmp_path, text)
    with pytest.raises(CosimError) as info:
        build_system(load(path), mode="in-process")
    return path, str(info.value)


def test_a_bank_without_units_is_refused_before_the_run_naming_both_ends_and_the_fix(tmp_path, bare_thrusters):
    text = mission_text(bare_thrusters)
    path, message = refusal(tmp_path, text)
    where = f"{path}:{line_of(text, N_REF)}: connections.5"
    assert message.startswith(f"{where}: allocation.n_ref_1 is in 'rpm' but thrusters.n_ref_1 declares no unit, "
                              "nor do 13 more connected variables of 'thrusters'")
    one_line = f"`units: {{n_ref_*: rpm, {TAU_UNITS[1:]}`"
    assert f"say under units.thrusters what unit the values of all 14 are in, in one line: {one_line}" in message
    assert "`assume_units: true`" in message
    result = CliRunner().invoke(main, ["check", str(path), "--in-process"])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert f"error: {where}: allocation.n_ref_1 is in 'rpm'" in result.output


def test_the_hints_one_line_in_the_vendors_own_unit_is_the_one_key_the_swap_needs(tmp_path, bare_thrusters):
    """The refusal's `units:` line, rpm written as the bank's rad/s, settles every connection at once; the
    record's `thrusters.sat_*` of our bank, which this one lacks, is a warning, not an error."""
    text = mission_text(bare_thrusters).replace("  record: [", "  record: [thrusters.sat_*, ")
    hinted = re.search(r"`units: (\{[^`]*\})`", refusal(tmp_path, text)[1]).group(1).replace("rpm", "rad/s")
    path = write_scenario(tmp_path, mission_text(bare_thrusters, f"    units: {hinted}\n").replace(
        "  record: [", "  record: [thrusters.sat_*, "))
    system = build_system(load(path), mode="in-process")
    assert any("no Real variable of unit 'thrusters' (not one of the project's) matches 'thrusters.sat_*'" in w
               for w in system.warnings)
    assert [c.factor for c in system.connections if c.dst == "thrusters"] == [2 * math.pi / 60] * 8
    for unit in system.units.values():
        unit.terminate()


def test_units_given_by_the_scenario_are_converted_and_the_mission_flies(tmp_path, bare_thrusters):
    extra = "    units: {n_ref_*: rad/s, n_*: rad/s}\n    assume_units: true\n"
    system = build_system(load(write_scenario(tmp_path, mission_text(bare_thrusters, extra))), mode="in-process")
    to_bank = [c for c in system.connections if c.dst == "thrusters"]
    assert len(to_bank) == 8 and all(c.factor == 2 * math.pi / 60 and c.offset == 0.0 for c in to_bank)
    assert {c.dst_var.physical_unit for c in to_bank} == {"rad/s"}
    # the bank's tau_* took the vehicle's N and N m: no conversion there
    assert [c.factor for c in system.connections if c.src == "thrusters"] == [1.0] * 6
    assert unit_notes(system.connections) == [
        "unit conversions: allocation.n_ref_1..8 [rpm] -> thrusters.n_ref_1..8 [rad/s] x 0.10472",
        "assumed units: thrusters.tau_{X,Y,Z} [N] taken from vehicle.tau_{X,Y,Z} (assume_units: true, not converted)",
        "assumed units: thrusters.tau_{K,M,N} [N.m] taken from vehicle.tau_{K,M,N} (assume_units: true, not "
        "converted)"]
    result = run_mission(system, tmp_path / "flies.csv")
    assert result.complete, result.error
    assert result.metrics["max_heave_error_m"] < 0.015
    data = np.array(result.rows)
    n_ref, n = (data[:, result.columns.index(c)] for c in ("allocation.n_ref_1", "thrusters.n_1"))
    assert n[-1] == pytest.approx(n_ref[-1] * 2 * math.pi / 60, abs=0.05 * abs(n[-1]) + 0.5)


def test_assume_units_takes_rpm_unconverted_as_asked_and_the_vehicle_does_not_fly(tmp_path, bare_thrusters):
    system = build_system(load(write_scenario(tmp_path, mission_text(bare_thrusters, "    assume_units: true\n"))),
                          mode="in-process")
    to_bank = [c for c in system.connections if c.dst == "thrusters"]
    assert [(c.dst_var.physical_unit, c.factor, c.offset) for c in to_bank] == [("rpm", 1.0, 0.0)] * 8
    assert conversions(system.connections) == []             # nothing converted, and nothing listed as such
    assert unit_notes(system.connections)[0] == ("assumed units: thrusters.n_ref_1..8 [rpm] taken from "
                                                 "allocation.n_ref_1..8 (assume_units: true, not converted)")
    result = run_mission(system, tmp_path / "rpm_as_rad_s.csv")
    # the bank's rad/s got the rpm numbers: 9.5 times the speed, 90 times the thrust; the mission fails
    assert not (result.complete and result.metrics["max_heave_error_m"] < 1.0)


def test_the_conversions_are_printed_by_check_and_run_and_stored_in_the_sidecar(tmp_path, bare_thrusters):
    extra = f"    units: {{n_ref_*: rad/s, n_*: rad/s, {TAU_UNITS[1:]}\n"
    path = write_scenario(tmp_path, mission_text(bare_thrusters, extra))
    line = "unit conversions: allocation.n_ref_1..8 [rpm] -> thrusters.n_ref_1..8 [rad/s] x 0.10472"
    checked = CliRunner().invoke(main, ["check", str(path), "--in-process"])
    assert checked.exit_code == 0, checked.output
    assert checked.output.count(line) == 1 and "assumed units" not in checked.output
    out = tmp_path / "run.csv"
    ran = CliRunner().invoke(main, ["run", str(path), "--in-process", "-o", str(out), "--no-progress"])
    assert ran.exit_code == 0, ran.output
    assert ran.output.count(f"  {line}\n") == 1
    meta = json.loads(out.with_suffix(".meta.json").read_text())
    assert meta["conversions"] == [{"src": "allocation.n_ref_1..8", "dst": "thrusters.n_ref_1..8", "from": "rpm",
                                    "to": "rad/s", "factor": 2 * math.pi / 60, "offset": 0.0}]
    assert meta["assumed_units"] == []


def test_a_bank_that_declares_its_units_is_converted_and_the_conversion_listed(tmp_path, third_party_fmus):
    """tp_thrusters declares rad/s itself: no key needed, the conversion is as before and now listed."""
    system = build_system(load(write_scenario(tmp_path, mission_text(third_party_fmus["tp_thrusters"]))),
                          mode="in-process")
    assert unit_notes(system.connections) == [
        "unit conversions: allocation.n_ref_1..8 [rpm] -> thrusters.n_ref_1..8 [rad/s] x 0.10472"]


def test_in_process_and_fmu_modes_apply_the_same_conversions(tmp_path, bare_thrusters, fmu_dir):
    extra = "    units: {n_ref_*: rad/s}\n    assume_units: true\n"
    path = write_scenario(tmp_path, mission_text(bare_thrusters, extra))
    systems = [build_system(load(path), mode=mode, fmu_dir=fmu_dir) for mode in ("in-process", "fmu")]
    for system in systems:
        for unit in system.units.values():
            unit.terminate()
    in_process, fmu = (conversions(s.connections) for s in systems)
    assert in_process == fmu and in_process[0]["factor"] == 2 * math.pi / 60
    assert unit_notes(systems[0].connections) == unit_notes(systems[1].connections)


def test_an_ssp_export_keeps_the_units_the_scenario_gave_and_imports_them_back(tmp_path, bare_thrusters, fmu_dir):
    from cosim import ssp
    path = write_scenario(tmp_path, mission_text(bare_thrusters, f"    units: {{n_ref_*: rad/s, n_*: rad/s, "
                                                                 f"{TAU_UNITS[1:]}\n"))
    archive = tmp_path / "bank.ssp"
    ssp.export(load(path), archive, fmu_dir=fmu_dir)
    loaded = ssp.load(archive, events=None, extract_to=tmp_path / "x")
    assert loaded.spec.units["thrusters"].units["n_ref_1"] == "rad/s"
    system = ssp.build_system(loaded, fmu_dir=fmu_dir)
    for unit in system.units.values():
        unit.terminate()
    assert conversions(system.connections) == [{"src": "allocation.n_ref_1..8", "dst": "thrusters.n_ref_1..8",
                                                "from": "rpm", "to": "rad/s", "factor": 2 * math.pi / 60,
                                                "offset": 0.0}]


@pytest.mark.parametrize("extra, key, message, hint", [
    ("    units: {m_ref_*: rad/s}\n", "m_ref_*", "no Real variable of unit 'thrusters' matches 'm_ref_*'",
     "thrusters's variables are T, k, n_ref_1"),
    ("    units: {n_ref_*: rad/sec}\n", "n_ref_*", "'rad/sec' (thrusters.n_ref_*) is not a unit of the project's "
     "unit table", "did you mean 'rad/s'"),
    ("    units: {n_ref_9: rad/s}\n", "n_ref_9", "unit 'thrusters' has no Real variable 'n_ref_9'", "did you mean"),
    ("    units: {n_ref_*: rad/s, n_*: rpm}\n", "n_*", "thrusters.n_ref_1 is matched by 'n_ref_*' (rad/s) and by "
     "'n_*' (rpm)", "by its full name"),
])
def test_a_pattern_that_matches_nothing_and_an_unknown_unit_are_errors_at_their_line(tmp_path, bare_thrusters,
                                                                                    extra, key, message, hint):
    text = mission_text(bare_thrusters, extra)
    path, error = refusal(tmp_path, text)
    assert error.startswith(f"{path}:{line_of(text, '    units: {')}: units.thrusters.units.{key}: {message}")
    assert hint in error


def test_units_cannot_overrule_a_unit_that_declares_its_own(tmp_path, third_party_fmus):
    text = mission_text(third_party_fmus["tp_thrusters"], "    units: {n_ref_*: rpm}\n")
    path, error = refusal(tmp_path, text)
    assert error.startswith(f"{path}:{line_of(text, '    units: {')}: units.thrusters.units.n_ref_*: "
                            "thrusters.n_ref_1 declares the unit 'rad/s'; `units:` gives 'rpm'")
    # the same unit is allowed: it says what the unit says
    text = mission_text(third_party_fmus["tp_thrusters"], "    units: {n_ref_*: rad/s}\n")
    build_system(load(write_scenario(tmp_path, text)), mode="in-process")


def test_an_output_that_would_take_two_units_is_refused(tmp_path, bare_thrusters):
    text = mission_text(bare_thrusters, "    units: {n_ref_*: rad/s}\n    assume_units: true\n").replace(
        "  - thrusters.tau_* -> vehicle.tau_*\n", "  - thrusters.tau_* -> vehicle.tau_*\n"
        "  - thrusters.n_1 -> controller.F_c_X\n  - thrusters.n_1 -> controller.F_c_K\n")
    path, error = refusal(tmp_path, text)
    assert f"{path}:{line_of(text, 'controller.F_c_K')}:" in error
    assert "thrusters.n_1 declares no unit and takes 'N' from controller.F_c_X" in error
    assert "but 'N.m' from controller.F_c_K" in error


def test_two_ends_without_units_pass_unchecked(tmp_path, third_party_fmus):
    """Nothing to check between two FMUs that both declare no unit: connected as they are, nothing listed."""
    path = write_scenario(tmp_path, f"step: 0.1\nstop: 0.5\nunits:\n  clock: {{fmu: {third_party_fmus['tp_clock']}}}\n"
                                    f"  gain: {{fmu: {third_party_fmus['tp_gain']}}}\nconnections:\n"
                                    "  - clock.y -> gain.u\n")
    system = build_system(load(path), mode="in-process")
    assert [(c.factor, c.offset) for c in system.connections] == [(1.0, 0.0)]
    assert unit_notes(system.connections) == []


def test_a_dcp_base_unit_converts_whatever_the_order_of_its_exponents():
    """A DCPX lists a base unit's exponents in its own order (kg m s A K mol cd rad), an FMU sorted."""
    def var(unit, base):
        return Variable("x", 0, "Real", "output", "continuous", None, 0.0, unit, "", base)
    rpm = var("rpm", ((("s", -1), ("rad", 1)), 2 * math.pi / 60, 0.0))
    rad_s = var("rad/s", ((("rad", 1), ("s", -1)), 1.0, 0.0))
    assert conversion(rpm, rad_s) == (2 * math.pi / 60, 0.0)
