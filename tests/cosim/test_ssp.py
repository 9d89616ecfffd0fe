"""SSP 1.0: export (archive contents, events as an OSP scenario), libcosim runs the archive with our
results, the archive runs back in our master, and SSPs of other tools (and broken ones) load or fail
clearly. docs/ssp.md describes what is tested here."""
import json
import math
import shutil
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from click.testing import CliRunner

from cosim import ssp
from cosim.cli import main
from cosim.errors import CosimError
from cosim.runner import run_system
from cosim.scenario import load
from cosim.ssp._libcosim_check import libcosim_step_convention, run_libcosim
from cosim.system import build_system
from conftest import ROOT, write_scenario

NS = {"ssd": ssp.SSD, "ssc": ssp.SSC, "ssv": ssp.SSV, "oms": ssp.OMS, "osp": ssp.OSP}


def mission(stop=10.0, pickup=5.0, scheme="jacobi"):
    """The sampling mission, shortened, with the 1 kg pick-up moved into it."""
    scenario = load(ROOT / "scenarios" / "sampling_1kg.yaml")
    scenario.spec.stop = stop
    scenario.spec.events[0].at = pickup
    scenario.spec.algorithm.type = scheme
    return scenario


def thrust_observer(stop=None, scheme=None):
    scenario = load(ROOT / "scenarios" / "thrust_observer.yaml")
    if stop is not None:
        scenario.spec.stop = stop
        scenario.spec.events = [e for e in scenario.spec.events if e.at < stop]
    if scheme is not None:
        scenario.spec.algorithm.type = scheme
    return scenario


def ours(scenario, fmu_dir, out, libcosim_steps=False):
    system = build_system(scenario, mode="fmu", fmu_dir=fmu_dir)
    if libcosim_steps:
        libcosim_step_convention(system)
    result = run_system(system, out)
    assert result.complete, result.error
    return result


def libcosim_rows(archive, result):
    """libcosim's trajectories of our recorded columns, as rows like ours after t = start."""
    run = run_libcosim(archive, result.columns[1:], scenario_json=archive.with_name(
        f"{archive.stem}.scenario.json"))
    assert run.time == [row[0] for row in result.rows[1:]]
    return np.array([run.columns[c] for c in result.columns[1:]]).T


# -- export -------------------------------------------------------------------------------------------

def test_export_writes_ssp_1_0_with_annotations_parameters_and_fmus(tmp_path, fmu_dir):
    report = ssp.export(ROOT / "scenarios" / "sampling_1kg.yaml", tmp_path / "m.ssp", fmu_dir=fmu_dir)
    with zipfile.ZipFile(tmp_path / "m.ssp") as archive:
        names = set(archive.namelist())
        root = ET.fromstring(archive.read("SystemStructure.ssd"))
        inside = json.loads(archive.read("resources/m.scenario.json"))
    assert names == {"SystemStructure.ssd", "resources/m.scenario.json"} | {
        f"resources/{n}.fmu" for n in ("Reference", "Controller", "Observer", "Thrusters", "Vehicle")}
    assert root.tag == f"{{{ssp.SSD}}}SystemStructureDescription" and root.get("version") == "1.0"
    system = root.find("ssd:System", NS)
    components = system.findall("ssd:Elements/ssd:Component", NS)
    assert [c.get("name") for c in components] == ["reference", "controller", "allocation", "thrusters",
                                                   "vehicle"]
    assert all(c.get("type") == "application/x-fmu-sharedlibrary" for c in components)
    # every wildcard expanded, one ssd:Connection per input driven
    expected = build_system(load(ROOT / "scenarios" / "sampling_1kg.yaml"), mode="in-process").connections
    connections = system.findall("ssd:Connections/ssd:Connection", NS)
    assert len(connections) == report.connections == len(expected) >= 50
    assert ("thrusters", "tau_Z", "vehicle", "tau_Z") in {
        tuple(c.get(k) for k in ("startElement", "startConnector", "endElement", "endConnector"))
        for c in connections}
    # the scenario's parameter value, inline, named relative to its component
    vehicle = next(c for c in components if c.get("name") == "vehicle")
    params = {p.get("name"): p.find("ssv:Real", NS).get("value") for p in vehicle.findall(
        "ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/"
        "ssv:Parameter", NS)}
    # z_0 and the start values the scenario gives its unconnected inputs (no cable force, still water,
    # no arm unit: its wrench and reflected inertia zero)
    assert params == {"z_0": "2.0", **{f"F_c_{k}": "0.0" for k in "XYZKMN"}, **{f"V_c_{k}": "0.0" for k in "NED"},
                      **{f"F_m_{k}": "0.0" for k in "XYZKMN"},
                      **{f"M_m_{i}{j}": "0.0" for i in range(1, 7) for j in range(i, 7)}}
    # OMSimulator's fixed-step master inside the system's annotations, libcosim's in the experiment
    master = system.find("ssd:Annotations/ssc:Annotation[@type='org.openmodelica']/oms:Annotations/"
                         "oms:SimulationInformation/oms:FixedStepMaster", NS)
    assert master.get("description") == "oms-ma" and float(master.get("stepSize")) == 0.01
    experiment = root.find("ssd:DefaultExperiment", NS)
    assert (float(experiment.get("startTime")), float(experiment.get("stopTime"))) == (0.0, 140.0)
    algorithm = experiment.find("ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']/"
                                "osp:Algorithm/osp:FixedStepAlgorithm", NS)
    assert float(algorithm.get("baseStepSize")) == 0.01
    rpm = root.find("ssd:Units/ssc:Unit[@name='rpm']/ssc:BaseUnit", NS)
    assert float(rpm.get("factor")) == 2 * math.pi / 60 and rpm.get("rad") == "1" and rpm.get("s") == "-1"
    # the event is reported and written as an OSP scenario beside the archive and inside it
    text = "\n".join(report.lines())
    assert "NOT in SystemStructure.ssd" in text and "at 71 s set vehicle.payload_mass = 1.0" in text
    beside = json.loads((tmp_path / "m.scenario.json").read_text())
    assert beside == inside and beside["end"] == 140.0
    assert beside["events"] == [{"time": 71.0, "model": "vehicle", "variable": "payload_mass",
                                 "action": "override", "value": 1.0}]


def test_ramp_becomes_one_override_per_step_with_the_masters_values(tmp_path, fmu_dir):
    ssp.export(ROOT / "scenarios" / "thrust_observer.yaml", tmp_path / "t.ssp", fmu_dir=fmu_dir)
    events = json.loads((tmp_path / "t.scenario.json").read_text())["events"]
    ramp = [e for e in events if e["variable"] == "tau_d_X" and 6.0 <= e["time"] <= 8.0]
    # every communication point of (6, 8] s: at 6 s the ramp writes the 10 it starts from (no change)
    assert len(ramp) == 200 and ramp[0]["time"] == 6.01 and ramp[-1] == {**ramp[-1], "time": 8.0, "value": -7.5}
    assert ramp[0]["value"] == pytest.approx(10.0 - 17.5 * 0.005, abs=1e-12)
    assert ramp[99]["time"] == 7.0 and ramp[99]["value"] == pytest.approx(1.25, abs=1e-12)
    assert len(events) == 207 and events == sorted(events, key=lambda e: e["time"])


def test_unit_conversion_is_a_linear_transformation_and_reads_back(tmp_path, fmu_dir):
    text = """
step: 0.01
stop: 0.1
units:
  thrusters: {builtin: thrusters, inputs: {n_ref_1: 600.0}}
  controller: {builtin: controller}
connections:
  - thrusters.n_1 -> controller.p        # rpm -> rad/s
"""
    path = write_scenario(tmp_path, text)
    ssp.export(path, tmp_path / "c.ssp", fmu_dir=fmu_dir)
    with zipfile.ZipFile(tmp_path / "c.ssp") as archive:
        root = ET.fromstring(archive.read("SystemStructure.ssd"))
    (conn,) = root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)
    transformation = conn.find("ssc:LinearTransformation", NS)
    assert conn.get("suppressUnitConversion") == "true"
    assert float(transformation.get("factor")) == 2 * math.pi / 60 and float(transformation.get("offset")) == 0
    thrusters = root.find("ssd:System/ssd:Elements/ssd:Component[@name='thrusters']", NS)
    value = thrusters.find(".//ssv:Parameter[@name='n_ref_1']/ssv:Real", NS)
    assert value.get("value") == "600.0"                     # input start values are bound as well
    loaded = ssp.load(tmp_path / "c.ssp", extract_to=tmp_path / "c")
    assert loaded.transformations == {} and loaded.spec.units["thrusters"].inputs == {"n_ref_1": 600.0}
    (connection,) = build_system(loaded, fmu_dir=fmu_dir).connections
    assert connection.factor == 2 * math.pi / 60

    # a transformation the units do not give: refused by `run`, applied by `import-ssp`
    ssd = tmp_path / "c" / "SystemStructure.ssd"
    ssd.write_text(ssd.read_text().replace(f'factor="{2 * math.pi / 60!r}"', 'factor="2.0"'))
    with pytest.raises(CosimError) as error:
        ssp.load(ssd)
    line = next(i for i, text in enumerate(ssd.read_text().splitlines(), 1) if "<ssd:Connection " in text)
    assert error.value.where == f"{ssd}:{line}" and "factor=2.0" in error.value.message
    assert "import-ssp" in error.value.hint
    applied = ssp.load(ssd, transformations="apply")
    (connection,) = ssp.build_system(applied, fmu_dir=fmu_dir).connections
    assert (connection.factor, connection.offset) == (2.0, 0.0)


# -- libcosim runs the archive ------------------------------------------------------------------------

def test_libcosim_runs_the_exported_mission_bit_identically_to_our_jacobi_master(tmp_path, fmu_dir):
    """10 s of the mission, 1 kg picked up at 5 s, all 5 units: libcosim's results to the last bit.

    libcosim's fixed-step algorithm exchanges like our Jacobi scheme; the one difference, the step
    size libcosim hands to fmi2DoStep ((t + h)/1e9 - t/1e9), is given to our units too.
    """
    pytest.importorskip("libcosimpy")
    scenario = mission()
    ssp.export(scenario, tmp_path / "m.ssp", fmu_dir=fmu_dir)
    result = ours(scenario, fmu_dir, tmp_path / "ours.csv", libcosim_steps=True)
    theirs = libcosim_rows(tmp_path / "m.ssp", result)
    mine = np.array(result.rows)[1:, 1:]
    assert mine.shape == theirs.shape and mine.shape[0] == 1000 and mine.shape[1] > 80
    np.testing.assert_array_equal(mine, theirs)
    z = result.columns.index("vehicle.z") - 1
    assert abs(mine[-1, z] - mine[498, z]) > 1e-4            # the pick-up at 5 s moved the vehicle


def test_libcosim_and_our_stock_jacobi_master_agree_on_an_open_loop(tmp_path, fmu_dir):
    """libcosim's steps differ from h by ulps (its nanoseconds converted to s); our units step by their
    grid's h whatever the host's rounding (fmus/common/clock.py): the two runs agree to the bit."""
    pytest.importorskip("libcosimpy")
    scenario = thrust_observer(stop=10.0, scheme="jacobi")
    ssp.export(scenario, tmp_path / "t.ssp", fmu_dir=fmu_dir)
    result = ours(scenario, fmu_dir, tmp_path / "ours.csv")
    theirs = libcosim_rows(tmp_path / "t.ssp", result)
    diff = np.abs(np.array(result.rows)[1:, 1:] - theirs)
    columns = result.columns[1:]
    assert diff.shape == (1000, len(columns)) and diff.max() == 0.0


# -- the archive back in our master ---------------------------------------------------------------------

def test_round_trip_through_the_archive_gives_the_same_run(tmp_path, fmu_dir):
    """thrust_observer.yaml -> .ssp (+ OSP scenario) -> our master: the same CSV, to the byte."""
    path = ROOT / "scenarios" / "thrust_observer.yaml"
    ssp.export(path, tmp_path / "t.ssp", fmu_dir=fmu_dir)
    loaded = ssp.load(tmp_path / "t.ssp", extract_to=tmp_path / "x")
    assert loaded.spec.algorithm.type == "gauss-seidel"
    assert loaded.spec.algorithm.order == ["allocation", "thrusters", "vehicle"]
    assert len(loaded.spec.events) == 207 and loaded.events_source == tmp_path / "t.scenario.json"
    direct = ours(load(path), fmu_dir, tmp_path / "direct.csv")
    back = run_system(build_system(loaded, fmu_dir=fmu_dir), tmp_path / "back.csv")
    assert back.complete, back.error
    assert back.columns == direct.columns and np.array_equal(back.rows, direct.rows)
    assert (tmp_path / "back.csv").read_bytes() == (tmp_path / "direct.csv").read_bytes()
    # without the file beside it, the archive's own copy of the events is used
    (tmp_path / "t.scenario.json").unlink()
    inside = ssp.load(tmp_path / "t.ssp", extract_to=tmp_path / "x")
    assert inside.events_source == tmp_path / "x" / "resources" / "t.scenario.json"
    assert [e.model_dump() for e in inside.spec.events] == [e.model_dump() for e in loaded.spec.events]
    assert ssp.load(tmp_path / "t.ssp", extract_to=tmp_path / "x", events=None).spec.events == []


OMS_LIKE = """<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
    name="model" version="1.0">
  <ssd:System name="root">
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="resources/model.ssv" />
    </ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="clock" type="application/x-fmu-sharedlibrary" source="resources/0001_clock.fmu">
        <ssd:Connectors>
          <ssd:Connector name="y" kind="output"><ssc:Real /></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="gain" type="application/x-fmu-sharedlibrary" source="resources/0002_gain.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real /></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real /></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="clock" startConnector="y" endElement="gain" endConnector="u" />
    </ssd:Connections>
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation>
            <oms:FixedStepMaster description="oms-ma" stepSize="0.100000" relativeTolerance="0.000100" />
          </oms:SimulationInformation>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.000000" stopTime="1.000000" />
</ssd:SystemStructureDescription>
"""

SSV = """<?xml version="1.0"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0"
    name="parameters">
  <ssv:Parameters>
    <ssv:Parameter name="gain.k"><ssv:Real value="4" /></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"""


def line_of(text, needle):
    return next(n for n, line in enumerate(text.splitlines(), 1) if needle in line)


def oms_like_archive(folder, third_party_fmus, ssd=OMS_LIKE, ssv=SSV, extra=()):
    path = folder / "model.ssp"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("SystemStructure.ssd", ssd)
        archive.writestr("resources/model.ssv", ssv)
        archive.write(third_party_fmus["tp_clock"], "resources/0001_clock.fmu")
        archive.write(third_party_fmus["tp_gain"], "resources/0002_gain.fmu")
        for name, data in extra:
            archive.writestr(name, data)
    return path


def test_an_ssp_in_the_style_of_omsimulator_runs_in_our_master(tmp_path, third_party_fmus):
    """System-level .ssv parameters, %f-formatted step and times, numbered resources, no events."""
    loaded = ssp.load(oms_like_archive(tmp_path, third_party_fmus), extract_to=tmp_path / "x")
    assert (loaded.spec.step, loaded.spec.start, loaded.spec.stop) == (0.1, 0.0, 1.0)
    assert loaded.spec.units["gain"].parameters == {"k": 4.0} and loaded.spec.algorithm.type == "jacobi"
    assert "step 0.1 s from the OMSimulator FixedStepMaster annotation" in loaded.notes
    result = run_system(build_system(loaded), tmp_path / "o.csv")
    assert result.complete, result.error
    t = np.array(result.rows)[:, 0]
    gain = np.array(result.rows)[:, result.columns.index("gain.y")]
    np.testing.assert_allclose(gain[1:], 4.0 * (t[1:] - 0.1), atol=1e-12)   # Jacobi: one step late


# -- what cannot be read is said clearly ----------------------------------------------------------------

def test_broken_ssps_give_errors_naming_the_file_and_what_to_do(tmp_path, third_party_fmus):
    def error(name, ssd=OMS_LIKE, ssv=SSV, extra=(), **kwargs):
        folder = tmp_path / name
        folder.mkdir()
        with pytest.raises(CosimError) as caught:
            build_system(ssp.load(oms_like_archive(folder, third_party_fmus, ssd, ssv, extra),
                                  extract_to=folder / "x", **kwargs))
        return caught.value

    no_step = error("no_step", OMS_LIKE.replace('stepSize="0.100000" ', ""))
    assert "no communication step" in no_step.message and "--step" in no_step.hint
    assert no_step.where.endswith("model.ssp:SystemStructure.ssd")
    unknown = error("unknown", OMS_LIKE.replace('endConnector="u"', 'endConnector="U"'))
    assert unknown.where.endswith(f"SystemStructure.ssd:{line_of(OMS_LIKE, '<ssd:Connection ')}: connections.0")
    assert "no variable 'U'" in unknown.message and "'u'" in unknown.hint
    missing = error("missing", OMS_LIKE.replace("0002_gain.fmu", "0003_gain.fmu"))
    assert "no such file in the SSP" in missing.message
    gain_line = line_of(OMS_LIKE, '<ssd:Component name="gain"')
    assert missing.where.endswith(f"SystemStructure.ssd:{gain_line}")
    outside = error("outside", OMS_LIKE.replace("resources/0002_gain.fmu", "../gain.fmu"))
    assert "outside the SSP" in outside.message
    parameter = error("parameter", ssv=SSV.replace("gain.k", "gain.kk"))
    assert "model.ssp:resources/model.ssv:5" in parameter.where and "'k'" in parameter.hint
    mapping = error("mapping", OMS_LIKE.replace(
        '<ssd:Connection startElement="clock" startConnector="y" endElement="gain" endConnector="u" />',
        '<ssd:Connection startElement="clock" startConnector="y" endElement="gain" endConnector="u">'
        '<ssc:BooleanMappingTransformation /></ssd:Connection>'))
    assert "BooleanMappingTransformation is not supported" in mapping.message
    unsafe = error("unsafe", extra=[("../../evil.txt", "x")])
    assert "points outside the archive" in unsafe.message and "SSP archive" in unsafe.message
    bad_xml = error("xml", OMS_LIKE.replace("</ssd:Elements>", ""))
    assert "not well-formed XML" in bad_xml.message
    events = tmp_path / "e.scenario.json"
    events.write_text(json.dumps({"events": [{"time": 0.5, "model": "gain", "variable": "k",
                                              "action": "bias", "value": 1.0}]}))
    bias = error("bias", events=events)
    assert "'bias' is not supported" in bias.message and bias.where == f"{events}: events[0]"
    off_grid = tmp_path / "g.scenario.json"
    off_grid.write_text(json.dumps({"events": [{"time": 0.25, "model": "gain", "variable": "k",
                                                "action": "override", "value": 1.0}]}))
    loaded = ssp.load(oms_like_archive(tmp_path, third_party_fmus), extract_to=tmp_path / "g",
                      events=off_grid)
    with pytest.raises(CosimError) as caught:
        build_system(loaded)
    assert caught.value.where == f"{off_grid}: events[0]: events.0.at" and "step grid" in caught.value.message


def test_cli_exports_runs_and_checks_archives_without_tracebacks(tmp_path, fmu_dir, third_party_fmus,
                                                                 monkeypatch):
    runner = CliRunner()
    out = tmp_path / "t.ssp"
    exported = runner.invoke(main, ["export-ssp", str(ROOT / "scenarios" / "thrust_observer.yaml"), str(out),
                                    "--fmu-dir", str(fmu_dir)])
    assert exported.exit_code == 0, exported.output
    assert "NOT in SystemStructure.ssd" in exported.output and "207 override actions" in exported.output
    monkeypatch.chdir(tmp_path)
    checked = runner.invoke(main, ["check", str(out)])
    assert checked.exit_code == 0 and "3 units, 14 connections, 207 events" in checked.output
    imported = runner.invoke(main, ["import-ssp", str(out), "--check", "--no-events"])
    assert imported.exit_code == 0 and "0 events" in imported.output
    no_step = oms_like_archive(tmp_path, third_party_fmus, OMS_LIKE.replace('stepSize="0.100000" ', ""))
    failed = runner.invoke(main, ["run", str(no_step)])
    assert failed.exit_code == 2 and "error:" in failed.output and "Traceback" not in failed.output
    stepped = runner.invoke(main, ["import-ssp", str(no_step), "--step", "0.1", "-o", "r.csv", "--no-progress"])
    assert stepped.exit_code == 0, stepped.output
    assert (tmp_path / "r.csv").read_text().splitlines()[0] == "time,clock.y,gain.y"
    garbage = tmp_path / "garbage.ssp"
    garbage.write_text("not a zip")
    assert runner.invoke(main, ["run", str(garbage)]).exit_code == 2
    shutil.rmtree(tmp_path / "build", ignore_errors=True)
