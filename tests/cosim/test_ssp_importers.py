"""An exported SSP that every importer reads the same (issue 17, item 7; docs/ssp.md).

OMSimulator imports no String connector and no ssv:String value (the FMU keeps its start value). The
export writes a String's meaning out as Real/Integer/Boolean parameters: an archive read without its
Strings runs as the archive itself. And the FMUs' InitialUnknowns declare their dependencies, so that
no importer sees an algebraic loop in the initialisation that is not there."""
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from cosim import build, ssp
from cosim.catalog import CATALOG
from cosim.runner import run_system
from cosim.scenario import load
from conftest import ROOT, fmu_in_initialization, outputs_when_each_input_changes, write_scenario

pytestmark = pytest.mark.xdist_group("ssp_importers")   # one worker: the export of `realistic`, made once

NS = {"ssd": ssp.SSD, "ssc": ssp.SSC, "ssv": ssp.SSV}
REALISTIC = ROOT / "scenarios" / "sampling_1kg_realistic.yaml"
STOP = 6.0


def short(path, stop=STOP):
    scenario = load(path)
    scenario.spec.stop = stop
    scenario.spec.events = [e for e in scenario.spec.events if e.at < stop]
    return scenario


def navigation_values(root):
    """{parameter: (ssv type, value)} of the navigation component's inline parameter set."""
    comp = root.find("ssd:System/ssd:Elements/ssd:Component[@name='navigation']", NS)
    values = {}
    for param in comp.iterfind("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/"
                               "ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
        (typed,) = list(param)
        values[param.get("name")] = (typed.tag.rpartition("}")[2], typed.get("value"))
    return values


def rewrite(archive, out, edit):
    """A copy of `archive` with its SystemStructure.ssd passed through `edit(root)`."""
    with zipfile.ZipFile(archive) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "SystemStructure.ssd":
                root = ET.fromstring(data)
                edit(root)
                data = ET.tostring(root, encoding="utf-8", xml_declaration=True)
            dst.writestr(info, data)
    return out


def without_strings(root):
    """What an importer without String support reads: no ssv:String value, no String connector."""
    for parent in root.iter():
        for child in list(parent):
            if child.tag == f"{{{ssp.SSV}}}Parameter" and child.find("ssv:String", NS) is not None:
                parent.remove(child)
            elif child.tag == f"{{{ssp.SSD}}}Connector" and child.find("ssc:String", NS) is not None:
                parent.remove(child)
    assert not list(root.iter(f"{{{ssp.SSV}}}String")) and not list(root.iter(f"{{{ssp.SSC}}}String"))


def run_archive(path, folder, fmu_dir, name):
    loaded = ssp.load(path, extract_to=folder / f"x_{name}")
    result = run_system(ssp.build_system(loaded, fmu_dir=fmu_dir), folder / f"{name}.csv")
    assert result.complete, result.error
    return result


@pytest.fixture(scope="module")
def realistic(tmp_path_factory, fmu_dir):
    folder = tmp_path_factory.mktemp("realistic")
    report = ssp.export(short(REALISTIC), folder / "real.ssp", fmu_dir=fmu_dir)
    return folder, report


def test_the_preset_string_is_written_out_as_the_parameters_it_sets(realistic):
    from fmus.navigation.model import PRESETS
    folder, report = realistic
    with zipfile.ZipFile(folder / "real.ssp") as archive:
        root = ET.fromstring(archive.read("SystemStructure.ssd"))
    values = navigation_values(root)
    # the String stays for the importers that take it, and the scenario's own values as they are
    assert values["preset"] == ("String", "bluerov2")
    assert values["latency"] == ("Real", "0.05") and values["seed"] == ("Integer", "1")
    # every parameter the preset sets to another value than the FMU's default, with the preset's value
    ideal, bluerov2 = PRESETS["ideal"], PRESETS["bluerov2"]
    expected = {name for name in bluerov2 if bluerov2[name] != ideal[name] and name != "latency"}
    written = set(values) - {"preset", "latency", "seed"}
    assert written == expected
    for name in written:
        assert values[name][0] == "Real" and float(values[name][1]) == bluerov2[name]
    assert list(report.expansions) == ["navigation"]
    assert [var.name for var, _ in report.expansions["navigation"].explicit] == [
        name for name in values if name in written]               # in the FMU's order, after the rest
    assert not any("OMSimulator drops" in w for w in report.warnings)
    assert any("preset = 'bluerov2' written out as" in line for line in report.lines())


def test_the_archive_without_its_strings_runs_as_the_archive(realistic, fmu_dir):
    folder, _ = realistic
    stripped = rewrite(folder / "real.ssp", folder / "stripped.ssp", without_strings)
    full = run_archive(folder / "real.ssp", folder, fmu_dir, "full")
    lost = run_archive(stripped, folder, fmu_dir, "stripped")
    assert lost.columns == full.columns and len(full.rows) == int(STOP / 0.01) + 1
    assert np.array_equal(np.asarray(lost.rows), np.asarray(full.rows))            # bit for bit

    # and the comparison has teeth: without the written-out parameters too, the unit runs `ideal`
    def bare(root):
        without_strings(root)
        comp = root.find("ssd:System/ssd:Elements/ssd:Component[@name='navigation']", NS)
        params = comp.find("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/"
                           "ssv:ParameterSet/ssv:Parameters", NS)
        for param in list(params):
            if param.get("name") not in ("latency", "seed"):
                params.remove(param)
    ideal = run_archive(rewrite(folder / "real.ssp", folder / "bare.ssp", bare), folder, fmu_dir, "bare")
    assert not np.array_equal(np.asarray(ideal.rows), np.asarray(full.rows))


def test_the_archive_runs_as_the_scenario(realistic, fmu_dir):
    from cosim.system import build_system
    folder, _ = realistic
    direct = run_system(build_system(short(REALISTIC), mode="fmu", fmu_dir=fmu_dir), folder / "direct.csv")
    back = run_archive(folder / "real.ssp", folder, fmu_dir, "back")
    assert back.columns == direct.columns and np.array_equal(np.asarray(back.rows), np.asarray(direct.rows))


def test_explicit_parameters_beside_the_preset_win_and_are_exported_as_given(tmp_path, fmu_dir):
    """The slave's rule: a parameter set explicitly overrides the preset's value; the export keeps it."""
    scenario = load(REALISTIC)
    scenario.spec.units["navigation"].parameters["sigma_z"] = 0.01
    scenario.spec.stop = 1.0
    scenario.spec.events = []
    ssp.export(scenario, tmp_path / "c.ssp", fmu_dir=fmu_dir)
    with zipfile.ZipFile(tmp_path / "c.ssp") as archive:
        values = navigation_values(ET.fromstring(archive.read("SystemStructure.ssd")))
    assert values["sigma_z"] == ("Real", "0.01")
    assert list(values).count("sigma_z") == 1 and "quant_z" in values


STRING_UNIT = '''
from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real, String


class TpLabel(Fmi2Slave):
    """A String parameter whose effect shows in no other parameter."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.label = "plain"
        self.y = 0.0
        self.register_variable(String("label", causality=Fmi2Causality.parameter,
                                      variability=Fmi2Variability.fixed, start="plain"))
        self.register_variable(Real("y", causality=Fmi2Causality.output, initial=Fmi2Initial.exact, start=0.0))

    def do_step(self, current_time, step_size):
        self.y = float(len(self.label))
        return True
'''


def test_a_string_that_cannot_be_written_out_gives_a_warning_not_an_error(tmp_path):
    from pythonfmu.builder import FmuBuilder
    source = tmp_path / "tp_label.py"
    source.write_text(STRING_UNIT)
    fmu = FmuBuilder.build_FMU(source, dest=tmp_path)
    path = write_scenario(tmp_path, f"""
name: label
step: 0.1
stop: 0.5
units:
  a: {{fmu: {fmu}, parameters: {{label: fancy}}}}
  b: {{fmu: {fmu}, parameters: {{label: plain}}}}
""")
    report = ssp.export(path, tmp_path / "l.ssp", fmu_dir=tmp_path / "fmus")
    warnings = [w for w in report.warnings if "OMSimulator drops" in w]
    assert len(warnings) == 1                 # b's value is the FMU's own start value: nothing is lost
    assert warnings[0].startswith("a.label = 'fancy' is a String parameter value")
    assert "no Real, Integer or Boolean parameter" in warnings[0]
    assert report.expansions["a"].explicit == [] and report.expansions["b"].explicit == []
    with zipfile.ZipFile(tmp_path / "l.ssp") as archive:
        root = ET.fromstring(archive.read("SystemStructure.ssd"))
    assert [e.get("value") for e in root.iter(f"{{{ssp.SSV}}}String")] == ["fancy", "plain"]


def test_the_export_stays_deterministic(realistic, fmu_dir, tmp_path):
    folder, _ = realistic
    ssp.export(short(REALISTIC), tmp_path / "real.ssp", fmu_dir=fmu_dir)
    assert (tmp_path / "real.ssp").read_bytes() == (folder / "real.ssp").read_bytes()


# -- InitialUnknowns ------------------------------------------------------------------------------------

def _declared(unknowns, names):
    return {names[int(u.get("index"))]: tuple(names[int(i)] for i in u.get("dependencies").split())
            for u in unknowns}


def _feedthrough_in_initialization_mode(path):
    """{output: inputs that change it at once when set in Initialization Mode}, measured through fmpy."""
    fmu, inputs, outputs = fmu_in_initialization(path, "initial")
    seen = {o.name: set() for o in outputs}
    for name, changes in outputs_when_each_input_changes(fmu, inputs, outputs, lambda v: v * 1.5 + 0.5).items():
        for out, b, a in changes:
            if b != a:
                seen[out].add(name)
    fmu.exitInitializationMode()
    fmu.terminate()
    fmu.freeInstance()
    return seen


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_initial_unknowns_declare_the_outputs_dependencies(fmu_dir, name):
    """Every InitialUnknown carries `dependencies`: the Outputs' own, plus (navigation only) the inputs
    it passes through in Initialization Mode; the FMU behaves as declared there."""
    path = build.fmu_path(CATALOG[name], fmu_dir)
    root = ET.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
    names = {i: v.get("name") for i, v in enumerate(root.find("ModelVariables"), start=1)}
    initial = root.findall("ModelStructure/InitialUnknowns/Unknown")
    assert initial and all(u.get("dependencies") is not None for u in initial)
    assert all(len(u.get("dependencies").split()) == len(u.get("dependenciesKind").split()) for u in initial)
    outputs = _declared(root.findall("ModelStructure/Outputs/Unknown"), names)
    initial = _declared(initial, names)
    assert set(initial) == set(outputs)                     # every output of ours is an initial unknown
    seen = _feedthrough_in_initialization_mode(path)
    for output, deps in initial.items():
        assert set(deps) == set(outputs[output]) | seen.get(output, set()), output
    if name == "navigation":
        assert initial["z"] == ("z_true",) and outputs["z"] == ()
    else:
        assert initial == outputs
    assert build.validate(path) == []
