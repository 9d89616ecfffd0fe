"""The sweep file: its points (grid, zip, seeded random draws, Latin hypercube), and the errors of a bad
file, each with the file, the line and the key, before anything runs."""
import pytest
from click.testing import CliRunner

from conftest import ROOT
from cosim.cli import main
from cosim.errors import CosimError
from cosim.sweep import load_sweep
from cosim.sweep.axes import points
from cosim.sweep.cases import check, resolve

BASE = ROOT / "scenarios" / "sampling_1kg.yaml"


def write(tmp_path, body):
    path = tmp_path / "sweep.yaml"
    path.write_text(f"base: {BASE}\noutput: {tmp_path / 'out'}\n" + body)
    return path


def values(sweep):
    return [{s.name: s.value for s in point} for point in points(sweep)]


def test_grid_product_and_zip(tmp_path):
    grid = ("grid:\n  a: {key: step, values: [0.01, 0.02]}\n"
            "  b: {key: units.vehicle.parameters.z_0, range: [0.0, 0.3, 0.1]}\n")
    product = values(load_sweep(write(tmp_path, grid)))
    assert len(product) == 8 and product[3] == {"a": 0.01, "b": 0.3}
    with pytest.raises(CosimError, match=r"sweep.yaml:6: combine: zipped axes must have the same number"):
        load_sweep(write(tmp_path, grid + "combine: zip\n"))


def test_random_axes_are_seeded_and_the_latin_hypercube_stratified(tmp_path):
    body = ("random:\n  samples: 10\n  seed: 7\n  latin_hypercube: {lhs}\n  axes:\n"
            "    m: {{key: 'events[vehicle.payload_mass].value', uniform: [0.0, 2.0]}}\n"
            "    t: {{key: 'events[vehicle.payload_mass].at', uniform: [61.0, 79.0], round: 0.01}}\n"
            "    x: {{key: units.vehicle.parameters.x_p, normal: [0.45, 0.02], clip: [0.4, 0.5]}}\n")
    first = values(load_sweep(write(tmp_path, body.format(lhs="true"))))
    assert first == values(load_sweep(write(tmp_path, body.format(lhs="true"))))
    assert sorted(int(p["m"] / 0.2) for p in first) == list(range(10))     # one draw in each tenth
    assert all(round(p["t"] * 100) == p["t"] * 100 and 0.4 <= p["x"] <= 0.5 for p in first)
    assert first != values(load_sweep(write(tmp_path, body.format(lhs="false"))))


@pytest.mark.parametrize("body, where, message", [
    ("grid:\n  m: {key: step, range: [0.0, 1.0, 0.0]}\n", "sweep.yaml:4: grid.m", "step > 0"),
    ("grid:\n  m: {key: step}\n", "sweep.yaml:4: grid.m", "exactly one of `values"),
    ("grid:\n  m: {key: units.vehicel.parameters.z_0, values: [1.0]}\n", "sweep.yaml:4: grid.m.key",
     "no unit 'vehicel'"),
    ("grid:\n  m: {key: 'events[vehicle.mass].value', values: [1.0]}\n", "sweep.yaml:4: grid.m.key",
     "no events of the base scenario target 'vehicle.mass'"),
    ("random:\n  samples: 3\n  seed: 1\n  axes:\n    m: {key: step, gauss: [0, 1]}\n",
     "sweep.yaml:7: random.axes.m.gauss", "Extra inputs"),
    ("grid:\n  m: {key: step, values: [0.01]}\nplots:\n  - {metric: wall_s, x: mass}\n",
     "sweep.yaml:6: plots.0.x", "'mass' is not an axis"),
])
def test_a_bad_sweep_file_names_its_line(tmp_path, body, where, message):
    with pytest.raises(CosimError) as caught:
        resolve(load_sweep(write(tmp_path, body)))
    assert str(caught.value).startswith(f"{tmp_path / where}") and message in str(caught.value)


def test_a_case_the_scenario_refuses_points_at_its_axis(tmp_path, fmu_dir):
    sweep = load_sweep(write(tmp_path, "grid:\n  mass:\n    key: 'events[vehicle.payload_mass].value'\n"
                                       "    values: [1.0, -1.0]\n"))
    first, second = resolve(sweep)
    check(first, sweep, fmu_dir)
    with pytest.raises(CosimError) as caught:
        check(second, sweep, fmu_dir)
    text = str(caught.value)
    assert text.startswith(f"{sweep.path}:5: grid.mass.key: case 1 (mass = -1.0):")
    assert "payload_mass = -1 kg is below its minimum 0 kg" in text and second.path.name in text
    # checked from the tree resolve made, the problem is still named at the resolved file's own line
    line = int(text.split(f"{second.path.name}:")[1].split(":")[0])
    assert "value: -1.0" in second.path.read_text().splitlines()[line - 1]


def test_the_command_line_gives_one_message_and_no_traceback(tmp_path):
    path = write(tmp_path, "grid:\n  m: {key: step, values: [0.01\n")
    result = CliRunner().invoke(main, ["sweep", str(path)])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert f"error: {path}:5: YAML syntax error" in result.output


@pytest.mark.parametrize("name, count", [("payload", 26), ("monte_carlo", 200), ("latency", 18), ("current", 14)])
def test_the_shipped_sweeps_resolve(tmp_path, fmu_dir, name, count):
    sweep = load_sweep(ROOT / "sweeps" / f"{name}.yaml")
    assert len(points(sweep)) == count
    sweep.spec.output = str(tmp_path / name)
    if sweep.spec.random is not None:
        sweep.spec.random.samples = 4          # writing all 200 cases' scenarios takes half a minute
    cases = resolve(sweep)
    assert len({c.key for c in cases}) == len(cases)
    for case in (cases[0], cases[-1]):
        check(case, sweep, fmu_dir)


def test_a_dcp_slave_is_refused(tmp_path):
    scenario = tmp_path / "hil.yaml"
    scenario.write_text(BASE.read_text().replace("    builtin: thrusters", "    dcp: bank.dcpx"))
    path = tmp_path / "sweep.yaml"
    path.write_text(f"base: {scenario}\noutput: {tmp_path / 'out'}\ngrid:\n  s: {{key: step, values: [0.01]}}\n")
    with pytest.raises(CosimError, match=r"sweep.yaml:1: base: unit 'thrusters' is a DCP slave"):
        resolve(load_sweep(path))


def test_cases_run_the_project_units_in_process_unless_the_base_or_cold_says_fmus(tmp_path):
    body = "grid:\n  a: {key: units.vehicle.parameters.z_0, values: [1.0, 2.0]}\n"
    warm = resolve(load_sweep(write(tmp_path, body)))
    assert all(case.fmus == {} and "mode: in-process" in case.path.read_text() for case in warm)
    cold = resolve(load_sweep(write(tmp_path, body)), cold=True)
    assert all(case.fmus and "mode: fmu" in case.path.read_text() for case in cold)
    assert {c.key for c in warm}.isdisjoint(c.key for c in cold)      # a cold case is not a warm case's record
    explicit = tmp_path / "explicit.yaml"
    explicit.write_text(BASE.read_text() + "mode: fmu\n")
    path = tmp_path / "sweep.yaml"
    path.write_text(f"base: {explicit}\noutput: {tmp_path / 'out2'}\n" + body)
    assert all(case.fmus for case in resolve(load_sweep(path)))       # the base asks for FMUs


def test_a_sweep_and_its_cases_are_named_by_their_files_and_an_old_name_key_is_warned(tmp_path):
    from cosim.sweep.run import check_sweep
    path = write(tmp_path, "name: payload\nset: {stop: 1.0, events: []}\ngrid:\n  m: {key: step, values: [0.01]}\n")
    sweep = load_sweep(path)
    assert sweep.name == "sweep"
    cases, warnings = check_sweep(sweep)
    assert warnings[0] == (f"{path}:3: name: `name: payload` is not used: a sweep is named by its file, 'sweep' "
                        "(the console, results/sweeps/sweep/); remove the key, or rename the file")
    assert cases[0].name.startswith("sweep_") and "name:" not in cases[0].path.read_text()
