"""A scenario's `sensors:` (cosim/sensors.py): the controller's latency design and the observer's k_n follow
from the sensor suite and the master's exchange; the rule gives the realistic scenarios the values they
were tuned with, a scenario's own values are kept, and a suite that cannot be read is a clear error."""
import pytest

from cosim.errors import CosimError
from cosim.scenario import ScenarioSpec, load
from cosim.system import build_system
from conftest import ROOT


def derived(scenario):
    """{unit: {parameter: value}} the system starts with, and its notes."""
    system = build_system(scenario, mode="in-process")
    try:
        values = {name: {var.name: value for var, value in rows} for name, rows in system.start_values.items()}
        return values, system.notes
    finally:
        for unit in system.units.values():
            unit.terminate()


def realistic(name="sampling_1kg_realistic.yaml", **changes):
    scenario = load(ROOT / "scenarios" / name)
    if changes:
        spec = scenario.spec.model_dump()
        for keys, value in changes.items():
            node = spec
            *path, last = keys.split("__")
            for key in path:
                node = node[key]
            node[last] = value
        scenario.spec = ScenarioSpec.model_validate(spec)
    return scenario


@pytest.mark.parametrize("name, transport, design", [
    ("sampling_1kg_realistic.yaml", 0.05, (0.1, 0.05)),           # 50 ms + half the 10 Hz hold; 400 Hz AHRS
    ("sampling_1kg_realistic_jacobi.yaml", 0.06, (0.12, 0.07))])   # Jacobi: +1 step measured, +4 around the loop
def test_the_navigation_units_suite_gives_the_values_the_realistic_scenarios_were_tuned_with(name, transport, design):
    values, notes = derived(realistic(name))
    controller = values["controller"]
    assert controller["sample_age"] is True
    assert [controller[f"transport_latency[{k}]"] for k in range(1, 7)] == [transport] * 6
    assert [controller[f"design_latency[{k}]"] for k in range(1, 7)] == [design[0]] * 3 + [design[1]] * 3
    assert [controller[f"dead_zone[{k}]"] for k in range(1, 7)] == [0.004] * 3 + [0.001] * 3
    assert values["allocation"]["k_n"] == 6.0                       # held fixes
    assert notes[0].startswith("sensors (unit 'navigation'): position 10 Hz 50 ms, depth 10 Hz 50 ms")


def test_fixes_fresh_at_every_step_predict_over_the_latency_alone_and_soften_the_observer():
    scenario = realistic(units__navigation__parameters__rate_position=0.0,
                         units__navigation__parameters__rate_depth=100.0,
                         units__navigation__parameters__rate_velocity=0.0)
    values, _ = derived(scenario)
    assert [values["controller"][f"design_latency[{k}]"] for k in range(1, 7)] == [0.05] * 6
    # the low-passed noise of a fix held T goes as sqrt(T): 100 Hz fixes, sqrt(1/10) of the 10 Hz dead zone
    assert values["controller"]["dead_zone[1]"] == pytest.approx(0.004 / 10 ** 0.5, rel=1e-6)
    assert values["allocation"]["k_n"] == 2.0
    five_hz = realistic(sensors={"latency": 0.05, "rate": 5.0, "rate_attitude": 400.0, "rate_rates": 400.0})
    values, notes = derived(five_hz)
    assert [values["controller"][f"design_latency[{k}]"] for k in range(1, 7)] == [0.15] * 3 + [0.05] * 3
    assert values["controller"]["dead_zone[3]"] == pytest.approx(0.004 * 2 ** 0.5, rel=1e-6)
    assert values["allocation"]["k_n"] == 6.0
    assert notes[0].startswith("sensors (the scenario's sensors:): position 5 Hz 50 ms")


def test_a_value_the_scenario_sets_is_kept_and_said_so():
    scenario = realistic(**{"units__controller__parameters__design_latency[2]": 0.2})
    values, notes = derived(scenario)
    assert values["controller"]["design_latency[2]"] == 0.2 and values["controller"]["design_latency[1]"] == 0.1
    assert "  controller: as the scenario sets them: design_latency[2]" in notes


def test_without_a_sensors_key_nothing_is_derived():
    values, notes = derived(load(ROOT / "scenarios" / "sampling_1kg.yaml"))
    assert notes == [] and "design_latency[1]" not in values["controller"]


@pytest.mark.parametrize("sensors, message", [
    ("sonar", "sensors: no unit 'sonar' in the scenario"),
    ("vehicle", "sensors: unit 'vehicle' declares no parameter latency, rate_position, latency_position ..."),
    ({"latency": 0.05, "rate_position": 10.0}, "sensors: no rate for the depth group")])
def test_a_suite_that_cannot_be_read_is_a_clear_error(sensors, message):
    with pytest.raises(CosimError) as error:
        derived(realistic(sensors=sensors))
    assert message in str(error.value)
