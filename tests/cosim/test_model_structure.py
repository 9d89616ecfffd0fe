"""The units' ModelStructure: every output declares its direct dependencies on the inputs, and the
built FMUs behave as declared (fmpy)."""
import zipfile
from xml.etree import ElementTree

import pytest

from cosim import build
from cosim.catalog import CATALOG
from cosim.dependencies import from_model_description
from conftest import FIXTURES, fmu_in_initialization, outputs_when_each_input_changes


@pytest.fixture(scope="module")
def ft_gain(tmp_path_factory):
    """An FMU on the project's FMI base whose output y depends directly on its input u."""
    from pythonfmu.builder import FmuBuilder
    return FmuBuilder.build_FMU(FIXTURES / "ft_gain.py", dest=tmp_path_factory.mktemp("ft_gain"))


def _slave(name):
    import importlib
    entry = CATALOG[name]
    return getattr(importlib.import_module(f"fmus.{entry.package}.{entry.module}"), entry.cls)(
        instance_name=name, resources=None)


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_every_output_declares_its_dependencies_as_the_slave_does(fmu_dir, name):
    from fmpy import read_model_description
    path = build.fmu_path(CATALOG[name], fmu_dir)
    root = ElementTree.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
    unknowns = root.findall("ModelStructure/Outputs/Unknown")
    assert unknowns and all(u.get("dependencies") is not None for u in unknowns)
    assert from_model_description(read_model_description(str(path))) == _slave(name).output_dependencies()


def _outputs_after_each_input_change(path, perturb):
    """{input: {output: (value before, value after the input is set)}}, at a communication point right after
    initialisation and after one doStep, in one fmpy instance; each input is set back afterwards."""
    fmu, inputs, outputs = fmu_in_initialization(path, "structure")
    fmu.exitInitializationMode()
    seen = {}
    for when in ("initialised", "stepped"):
        if when == "stepped":
            fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
        for name, changes in outputs_when_each_input_changes(fmu, inputs, outputs, perturb).items():
            seen[when, name] = {out: (b, a) for out, b, a in changes}
    fmu.terminate()
    fmu.freeInstance()
    return seen


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_an_output_declared_independent_of_an_input_does_not_change_when_it_is_set(fmu_dir, name):
    path = build.fmu_path(CATALOG[name], fmu_dir)
    declared = _slave(name).output_dependencies()
    seen = _outputs_after_each_input_change(path, lambda value: value * 1.5 + 0.5)
    for (when, input_name), values in seen.items():
        for output, (before, after) in values.items():
            if input_name not in declared[output]:
                assert after == before, f"{name}.{output} changed with {input_name} without a doStep ({when})"


def test_an_output_declared_dependent_changes_when_its_input_is_set(ft_gain):
    seen = _outputs_after_each_input_change(ft_gain, lambda value: value + 1.0)
    for when in ("initialised", "stepped"):
        assert seen[when, "u"]["y"] == (0.0, 2.0)            # y = k u at once
        assert seen[when, "u"]["x"][0] == seen[when, "u"]["x"][1]


@pytest.mark.parametrize("name", ["controller", "vehicle", "thrusters", "observer", "navigation"])
def test_the_inputs_reach_the_outputs_through_a_step(name):
    """The independence above is not for want of an effect: after a doStep every unit shows its inputs."""
    slaves = [_slave(name), _slave(name)]
    for slave in slaves:
        slave.setup_experiment(0.0, None, None)
        slave.enter_initialization_mode()
        slave.exit_initialization_mode()
    inputs = [row["vr"] for row in slaves[1].describe() if row["causality"] == "input"]
    slaves[1].set_real(inputs, [value * 1.5 + 0.5 for value in slaves[1].get_real(inputs)])
    outputs = [row["vr"] for row in slaves[0].describe() if row["causality"] == "output"]
    for slave in slaves:
        slave.do_step(0.0, 0.01)
    assert slaves[0].get_real(outputs) != slaves[1].get_real(outputs)


def test_the_interfaces_doc_lists_a_declared_feed_through():
    import importlib.util
    from cosim.interfaces import _feedthrough
    spec = importlib.util.spec_from_file_location("ft_gain", FIXTURES / "ft_gain.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    slave = module.FtGain(instance_name="doc", resources=None)
    assert _feedthrough(slave.output_dependencies()) == \
        "\nDirect feed-through: `y` on `u`; every other output changes in doStep only."
    assert _feedthrough(_slave("vehicle").output_dependencies()) == \
        "\nDirect feed-through: none; every output changes in doStep only."
