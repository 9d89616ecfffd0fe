"""The master derives the Gauss-Seidel order from the units' direct feed-through when a scenario gives
none, and names an algebraic loop at the scenario's `algorithm`."""
import pytest

from cosim.errors import CosimError
from cosim.scenario import load
from cosim.system import build_system
from conftest import FIXTURES, ROOT, write_scenario


@pytest.fixture(scope="module")
def ft_gain(tmp_path_factory):
    """An FMU on the project's FMI base whose output y depends directly on its input u."""
    from pythonfmu.builder import FmuBuilder
    return FmuBuilder.build_FMU(FIXTURES / "ft_gain.py", dest=tmp_path_factory.mktemp("ft_gain"))


CLOCK_GAIN = """\
step: 0.1
stop: 1.0
algorithm: {{type: gauss-seidel}}
units:
  gain: {{fmu: {gain}}}
  clock: {{fmu: {clock}, assume_units: true}}
connections:
  - clock.y -> gain.u
"""


def test_without_an_order_a_source_steps_before_the_unit_it_feeds_through(tmp_path, third_party_fmus, ft_gain):
    for gain in (ft_gain, third_party_fmus["tp_gain"]):     # declared, and no dependencies attribute (all)
        path = write_scenario(tmp_path, CLOCK_GAIN.format(gain=gain, clock=third_party_fmus["tp_clock"]))
        system = build_system(load(path))
        for unit in system.units.values():
            unit.terminate()
        assert system.order == ["clock", "gain"]


def test_without_feed_through_the_scenario_order_is_kept(tmp_path):
    text = (ROOT / "scenarios" / "sampling_1kg.yaml").read_text()
    text = text.replace("  order: [controller, allocation, thrusters, vehicle, reference]\n", "")
    scenario = load(write_scenario(tmp_path, text))
    assert scenario.spec.algorithm.order is None and scenario.spec.algorithm.type == "gauss-seidel"
    assert build_system(scenario, mode="in-process").order == list(scenario.spec.units)


LOOP = """\
step: 0.1
stop: 1.0
algorithm:
  type: gauss-seidel
units:
  clock: {{fmu: {clock}}}
  p: {{fmu: {gain}}}
  q: {{fmu: {gain}}}
connections:
  - p.y -> q.u
  - q.y -> p.u
"""


def test_an_algebraic_loop_is_named_at_the_scenarios_algorithm(tmp_path, third_party_fmus, ft_gain):
    path = write_scenario(tmp_path, LOOP.format(clock=third_party_fmus["tp_clock"], gain=ft_gain))
    with pytest.raises(CosimError) as caught:
        build_system(load(path))
    message = str(caught.value)
    assert f"{path}:3: algorithm: algebraic loop through p, q: p.y -> q.u => q.y -> p.u => p.y" in message
    assert "give `algorithm.order`" in message
    text = LOOP.format(clock=third_party_fmus["tp_clock"], gain=ft_gain).replace(
        "  type: gauss-seidel\n", "  type: gauss-seidel\n  order: [clock, p, q]\n")
    assert build_system(load(write_scenario(tmp_path, text))).order == ["clock", "p", "q"]
