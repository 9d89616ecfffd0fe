"""cosim.dependencies on plain data: the Gauss-Seidel order of the direct feed-through, algebraic loops,
and the dependencies of an FMI 2.0 modelDescription.xml (no FMU needed)."""
import pytest

from cosim.dependencies import AlgebraicLoop, OrderError, from_model_description, gauss_seidel_order


def test_without_feed_through_the_scenario_order_stays():
    dependencies = {"vehicle": {"x": ()}, "controller": {"tau": ()}}
    connections = [("vehicle", "x", "controller", "x"), ("controller", "tau", "vehicle", "tau")]
    assert gauss_seidel_order(["controller", "vehicle"], dependencies, connections) == ["controller", "vehicle"]
    assert gauss_seidel_order(["vehicle", "controller"], dependencies, connections) == ["vehicle", "controller"]


def test_a_unit_steps_after_the_units_whose_outputs_it_feeds_through():
    # sensor -> filter (feeds through) -> gain (feeds through); the plant's state feeds the sensor
    dependencies = {"gain": {"y": ("u",)}, "filter": {"y": ("u",)}, "sensor": {"y": ()}, "plant": {"x": ()}}
    connections = [("filter", "y", "gain", "u"), ("sensor", "y", "filter", "u"), ("plant", "x", "sensor", "u"),
                   ("gain", "y", "plant", "u")]
    order = gauss_seidel_order(["gain", "filter", "sensor", "plant"], dependencies, connections)
    assert order == ["sensor", "filter", "gain", "plant"]


def test_ties_keep_the_scenario_order():
    dependencies = {"a": {"y": ()}, "b": {"y": ("u",)}, "c": {"y": ()}, "d": {"y": ("u",)}}
    connections = [("c", "y", "b", "u"), ("a", "y", "d", "u")]
    # a and c are free; b waits for c, d for a: the lowest scenario index goes first whenever units are free
    assert gauss_seidel_order(["d", "c", "b", "a"], dependencies, connections) == ["c", "b", "a", "d"]


def test_an_input_that_feeds_no_output_orders_nothing():
    dependencies = {"a": {"y": ("u",)}, "b": {"z": ("v",)}}       # b's input w feeds nothing
    assert gauss_seidel_order(["b", "a"], dependencies, [("a", "y", "b", "w")]) == ["b", "a"]


def test_an_algebraic_loop_is_named_with_its_units_and_variables():
    dependencies = {"plant": {"x": ()}, "p": {"y": ("e",)}, "q": {"e": ("y",)}}
    connections = [("plant", "x", "p", "x"), ("p", "y", "q", "y"), ("q", "e", "p", "e")]
    with pytest.raises(AlgebraicLoop) as caught:
        gauss_seidel_order(["plant", "p", "q"], dependencies, connections)
    assert caught.value.loop == [("p", "y"), ("q", "y"), ("q", "e"), ("p", "e")]
    assert str(caught.value).startswith("algebraic loop through p, q: p.y -> q.y => q.e -> p.e => p.y ")


def test_a_unit_that_feeds_itself_through_is_a_loop():
    with pytest.raises(AlgebraicLoop, match=r"through gain: gain.y -> gain.u => gain.y"):
        gauss_seidel_order(["gain"], {"gain": {"y": ("u",)}}, [("gain", "y", "gain", "u")])


def test_a_cycle_of_units_without_an_algebraic_loop_has_no_order():
    # a.q -> b.v feeds b.z, b.w -> a.u feeds a.y: each unit must step first, no variable loop
    dependencies = {"a": {"y": ("u",), "q": ()}, "b": {"z": ("v",), "w": ()}, "c": {"o": ("i",)}}
    connections = [("a", "q", "b", "v"), ("b", "w", "a", "u"), ("b", "z", "c", "i")]
    with pytest.raises(OrderError) as caught:
        gauss_seidel_order(["c", "a", "b"], dependencies, connections)
    assert not isinstance(caught.value, AlgebraicLoop)
    assert "there is no algebraic loop" in str(caught.value)
    assert "b before a (b.w -> a.u, on which a.y depends directly)" in str(caught.value)
    assert "a before b (a.q -> b.v, on which b.z depends directly)" in str(caught.value)


MODEL_DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{0}">
  <CoSimulation modelIdentifier="m"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="z" valueReference="4" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="w" valueReference="5" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4"/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies="2" dependenciesKind="dependent"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
"""


def test_model_description_dependencies_absent_means_every_input(tmp_path):
    from fmpy import read_model_description
    path = tmp_path / "modelDescription.xml"
    path.write_text(MODEL_DESCRIPTION)
    assert from_model_description(read_model_description(str(path))) == {"y": ("u", "v"), "z": (), "w": ("v",)}
